#!/usr/bin/env bash
# symx run and symx train under mpirun (docs/scale-out.md), against a
# one-process run of the same config, byte for byte (summary.json without its
# provenance, a sidecar without its wall time); a rank killed mid-run, resumed
# with another number of ranks; ranks whose files differ from rank 0's.
# usage: mpi_test.sh BUILD_DIR SOURCE_DIR run|train|kill|errors
set -u
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
mode=$3
symx="$build/bin/symx"
# CI runs as root; two cores here, so -n 3 oversubscribes
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mpi=(mpirun --oversubscribe)
work=$(mktemp -d /tmp/symx_mpi_XXXXXX)
trap '[ -n "${SYMX_KEEP:-}" ] || rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# summary.json up to its last object, "provenance" (times and cores differ every run)
results_of() { sed '/^  "provenance": {$/,$d' "$1"; }
same_results() {  # same_results A B: two results folders of symx run
  local ok=0
  cmp -s "$1/episodes.csv" "$2/episodes.csv" || { fail "$1/episodes.csv and $2/episodes.csv differ"; ok=1; }
  cmp -s <(results_of "$1/summary.json") <(results_of "$2/summary.json") ||
    { fail "$1/summary.json and $2/summary.json differ"; ok=1; }
  [ -s "$1/episodes.csv" ] || { fail "$1/episodes.csv is empty"; ok=1; }
  return $ok
}

# run.yaml over the first N shipped models: three policies, E episodes
run_config() {
  local n=$1 episodes=$2 models=""
  for f in $(ls "$src"/models/exp1/*.pt | head -n "$n"); do models="$models${models:+, }$f"; done
  cat > run.yaml <<YAML
env: {task: widowx_reach, start: fixed, episodes: $episodes, seed: 1}
models:
  exp1: [$models]
plugin_path: [$build/lib/symx/plugins]
plugins:
  - {name: reflect_y, preset: reflection}
  - {name: rotate_base, preset: rotation}
policies:
  base: {candidates: []}
  reflection: {candidates: [reflect_y]}
  group: {candidates: [reflect_y, rotate_base, [rotate_base, reflect_y]]}
output: results
figures: false
threads: 2
YAML
}

case "$mode" in
run)
  run_config 4 6
  "$symx" run --no-progress -o one run.yaml > one.log 2>&1 || fail "one process: $(cat one.log)"
  for n in 2 3; do
    "${mpi[@]}" -n $n "$symx" run --no-progress -o ranks$n run.yaml > ranks$n.log 2>&1 ||
      fail "mpirun -n $n: $(cat ranks$n.log)"
    grep -q "12 jobs (4 models, 3 policies, 6 episodes each) on $n ranks" ranks$n.log || fail "mpirun -n $n: $(head -1 ranks$n.log)"
    same_results one ranks$n && pass "mpirun -n $n symx run = one process"
    # the provenance names every other rank's host and machine (rank 0's is "machine")
    /usr/bin/python3 - ranks$n/summary.json $n <<'PY' || fail "mpirun -n $n: summary.json's other_ranks"
import json, socket, sys
p = json.load(open(sys.argv[1]))["provenance"]
ranks = p["other_ranks"]
assert [r["rank"] for r in ranks] == list(range(1, int(sys.argv[2]))), ranks
assert all(r["host"] == socket.gethostname() and r["machine"] == p["machine"] for r in ranks), ranks
PY
    grep -q '"other_ranks": \[\],' one/summary.json || fail "one process: other_ranks is not []"
  done
  # resume across rank counts: jobs finished under 3 ranks are reused under 2
  rm ranks3/summary.json ranks3/episodes.csv ranks3/jobs/exp1__a2c_seed001__*.csv
  "${mpi[@]}" -n 2 "$symx" run --no-progress -o ranks3 run.yaml > resumed.log 2>&1 || fail "resume: $(cat resumed.log)"
  grep -q ", 9 already done" resumed.log || fail "resume under 2 ranks: $(head -1 resumed.log)"
  same_results one ranks3 && pass "3 ranks, resumed under 2 = one process"
  ;;
train)
  for n in 1 2 3; do
    mkdir -p t$n
    printf 'task: widowx_reach\nstart: fixed\nseeds: {first: 0, count: 5}\nsteps: 4000\nensemble: 2\nthreads: 2\noutput: out\nlog: true\neval_episodes: 10\nfigures: false\n' > t$n/train.yaml
    if [ $n = 1 ]; then
      (cd t$n && "$symx" train --no-progress train.yaml) > t$n.log 2>&1 || fail "one process: $(cat t$n.log)"
    else
      (cd t$n && "${mpi[@]}" -n $n "$symx" train --no-progress train.yaml) > t$n.log 2>&1 || fail "mpirun -n $n: $(cat t$n.log)"
      grep -q "on $n ranks" t$n.log || fail "mpirun -n $n: $(tail -1 t$n.log)"
    fi
  done
  for n in 2 3; do
    same=1
    [ "$(ls t1/out | wc -l)" = 15 ] || { fail "one process wrote $(ls t1/out | wc -l) files, expected 15"; same=0; }
    for f in $(ls t1/out); do
      case $f in
        *.json) cmp -s <(grep -v ensemble_wall_time_s t1/out/$f) <(grep -v ensemble_wall_time_s t$n/out/$f) ;;
        *) cmp -s t1/out/$f t$n/out/$f ;;
      esac || { fail "mpirun -n $n train: $f differs"; same=0; }
    done
    [ "$(ls t$n/out | wc -l)" = 15 ] || { fail "mpirun -n $n wrote $(ls t$n/out | wc -l) files"; same=0; }
    cmp -s <(grep '^seed' t1.log | sed 's#-> .*##') <(grep '^seed' t$n.log | sed 's#-> .*##') ||
      { fail "mpirun -n $n train: other summary lines"; same=0; }
    [ $same = 1 ] && pass "mpirun -n $n symx train = one process"
  done
  # resume across rank counts: two models gone from the 3-rank folder, retrained under 2
  # ranks, as one process retrains them in its own folder
  rm t1/out/a2c_seed001.* t1/out/a2c_seed004.* t3/out/a2c_seed001.* t3/out/a2c_seed004.*
  (cd t1 && "$symx" train --no-progress train.yaml) > r1.log 2>&1 || fail "one process resume: $(cat r1.log)"
  (cd t3 && "${mpi[@]}" -n 2 "$symx" train --no-progress train.yaml) > r3.log 2>&1 || fail "resume: $(cat r3.log)"
  grep -q "^train: 3 of 5 models already trained" r3.log || fail "resume under 2 ranks: $(head -1 r3.log)"
  same=1
  for f in $(ls t1/out); do
    case $f in
      *.json) cmp -s <(grep -v ensemble_wall_time_s t1/out/$f) <(grep -v ensemble_wall_time_s t3/out/$f) ;;
      *) cmp -s t1/out/$f t3/out/$f ;;
    esac || { fail "resumed train: $f differs"; same=0; }
  done
  [ "$(ls t3/out | wc -l)" = 15 ] || { fail "resumed under 2 ranks: $(ls t3/out | wc -l) files"; same=0; }
  [ $same = 1 ] && pass "3 ranks, resumed under 2 = one process resumed"
  ;;
kill)
  # rank 1 of 3 is killed once some jobs are done: the finished ones stay in
  # jobs/, and a run with 2 ranks does only the rest
  run_config 20 200
  total=60
  "${mpi[@]}" -n 3 "$symx" run --no-progress -o killed run.yaml > killed.log 2>&1 &
  mpirun_pid=$!
  victim=""
  for _ in $(seq 1200); do
    if [ -z "$victim" ]; then  # rank 1, found before the jobs start so that the kill is quick
      for p in $(pgrep -P $mpirun_pid); do
        grep -qz '^OMPI_COMM_WORLD_RANK=1$' /proc/$p/environ 2>/dev/null && victim=$p
      done
    fi
    [ -n "$victim" ] && [ "$(ls killed/jobs 2>/dev/null | grep -c '\.csv$')" -ge 2 ] && break
    sleep 0.05
  done
  [ -n "$victim" ] && kill -9 "$victim"
  wait $mpirun_pid
  status=$?
  [ -n "$victim" ] || fail "no rank 1 found among the children of mpirun"
  [ $status -ne 0 ] || fail "mpirun ended with 0 after rank 1 was killed (finished first? make the run longer)"
  kept=$(ls killed/jobs | grep -c '\.csv$')
  [ -e killed/summary.json ] && fail "a killed run wrote summary.json"
  [ "$kept" -ge 2 ] && [ "$kept" -lt $total ] || fail "after the kill $kept of $total job files"
  "${mpi[@]}" -n 2 "$symx" run --no-progress -o killed run.yaml > resumed.log 2>&1 || fail "resume: $(cat resumed.log)"
  grep -q ", $kept already done" resumed.log || fail "resume: expected $kept already done: $(head -1 resumed.log)"
  "$symx" run --no-progress -o one run.yaml > one.log 2>&1 || fail "one process: $(cat one.log)"
  same_results one killed && pass "rank 1 killed after $kept of $total jobs; resumed under 2 ranks = one process"
  ;;
errors)
  # no shared file system: each rank reads its own copies; rank 1's models differ from rank 0's
  run_config 2 4
  mkdir -p other
  sed "s#$src/models/exp1/a2c_seed000.pt#$work/other/a2c_seed000.pt#; s#$src/models/exp1/a2c_seed001.pt#$work/other/a2c_seed001.pt#" run.yaml > other.yaml
  cp "$src/models/exp1/a2c_seed002.pt" other/a2c_seed000.pt
  cp "$src/models/exp1/a2c_seed003.pt" other/a2c_seed001.pt
  "${mpi[@]}" -n 1 "$symx" run --no-progress -j 1 -o mixed run.yaml : -n 1 "$symx" run --no-progress -j 1 -o mixed other.yaml \
    > mixed.log 2>&1 && fail "ranks with different models: exit 0"
  grep -q "^symx run: rank 1: its jobs differ from rank 0's (other model or plugin files, another config, another symx on that node, or numerics: fast where its CPU has no native engine)$" mixed.log &&
    pass "a rank with other model files is an error naming it" || fail "other models: $(cat mixed.log)"
  # symx train: a rank with other training settings
  printf 'task: widowx_reach\nstart: fixed\nseeds: [0, 1]\nsteps: 400\noutput: out\nfigures: false\n' > t0.yaml
  sed 's/steps: 400/steps: 800/' t0.yaml > t1.yaml
  "${mpi[@]}" -n 1 "$symx" train --no-progress t0.yaml : -n 1 "$symx" train --no-progress t1.yaml > train.log 2>&1 &&
    fail "ranks with other training settings: exit 0"
  grep -q "^symx train: t0.yaml: training failed: rank 1: its training settings differ from rank 0's (another config or another symx on that node)$" train.log &&
    pass "a rank with other training settings is an error naming it" || fail "other settings: $(cat train.log)"
  # the same settings but no training logs on rank 1: its files would differ from a one-process run's
  printf 'log: false\n' | cat t0.yaml - > t2.yaml
  "${mpi[@]}" -n 1 "$symx" train --no-progress t0.yaml : -n 1 "$symx" train --no-progress t2.yaml > nolog.log 2>&1 &&
    fail "a rank without logs: exit 0"
  grep -q "^symx train: t0.yaml: training failed: rank 1: its training settings differ from rank 0's" nolog.log &&
    pass "a rank with log: false is an error naming it" || fail "log: false: $(cat nolog.log)"
  # a rank that cannot load the run
  "${mpi[@]}" -n 1 "$symx" run --no-progress -o missing run.yaml : -n 1 "$symx" run --no-progress -o missing nosuch.yaml \
    > missing.log 2>&1 && fail "a rank without its config: exit 0"
  grep -q "^symx run: rank 1: on .*: nosuch.yaml" missing.log && pass "a rank that cannot load its config is one line naming it" ||
    fail "missing config on rank 1: $(cat missing.log)"
  # a rank bound to one core but given two threads is warned about, once
  if [ "$(nproc)" -ge 2 ]; then
    mpirun --bind-to core -n 2 "$symx" run --no-progress -j 2 -o bound run.yaml > bound.log 2>&1 || fail "bound: $(cat bound.log)"
    mpirun --bind-to none -n 2 "$symx" run --no-progress -j 2 -o free run.yaml > free.log 2>&1 || fail "free: $(cat free.log)"
    [ "$(grep -c '^symx run: warning: rank 0 may use 1 core but runs 2 threads (mpirun binds ranks to cores); give mpirun --bind-to none, or fewer threads$' bound.log)" = 1 ] &&
      ! grep -q warning free.log && pass "a rank bound to fewer cores than its threads: one warning" ||
      fail "binding warning: $(cat bound.log free.log)"
  fi
  # rank 0 cannot load: the other ranks end without a word
  "${mpi[@]}" -n 2 "$symx" run --no-progress nosuch.yaml > none.log 2>&1 && fail "no config: exit 0"
  [ "$(grep -c '^symx run: nosuch.yaml' none.log)" = 1 ] && pass "no config: one line, from rank 0" || fail "no config: $(cat none.log)"
  ;;
*)
  echo "usage: mpi_test.sh BUILD_DIR SOURCE_DIR run|train|kill|errors" >&2
  exit 2
  ;;
esac
[ $failures = 0 ] && echo "mpi_test $mode: all passed" || echo "mpi_test $mode: $failures failed"
[ $failures = 0 ]
