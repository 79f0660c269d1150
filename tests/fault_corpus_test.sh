#!/usr/bin/env bash
# The fault corpus (docs/fault_corpus.md) against the built binary: bad
# configs, models, plugins and options, signals, a full disk and a read-only
# results folder. Each case checks the exit status, exactly one line on stderr
# that contains the expected text, and no abort, backtrace or hang.
# usage: fault_corpus_test.sh BUILD_DIR SOURCE_DIR
set -u
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
symx="$build/bin/symx"
test_plugins="$build/tests/plugins"
work=$(mktemp -d /tmp/symx_corpus_XXXXXX)
mounts=()
cleanup() {
  for m in "${mounts[@]}"; do umount "$m" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$work/results"
cd "$work" || exit 1
cp "$src/models/exp1/a2c_seed000.pt" m0.pt
cp "$src/models/exp1/a2c_seed001.pt" m1.pt

# same_summary A B: two summary.json hold the same results (their provenance,
# summary.json's last object with the date and times, left out)
same_summary() {
  cmp -s <(sed '/^  "provenance": {$/,$d' "$1") <(sed '/^  "provenance": {$/,$d' "$2")
}

# expect NAME RC TEXT CMD...: run CMD in $work, compare; the verdict goes to results/NAME
expect() {
  local name=$1 want_rc=$2 text=$3
  shift 3
  local err="$work/results/$name.err"
  timeout 60 "$@" > "$work/results/$name.out" 2> "$err"
  local rc=$? lines
  lines=$(wc -l < "$err")
  local why=""
  if [ "$rc" != "$want_rc" ]; then why="exit $rc, expected $want_rc"; fi
  if [ "$want_rc" != 0 ] && [ "$lines" != 1 ]; then why="$why; $lines stderr lines, expected 1"; fi
  if [ -n "$text" ] && ! grep -qF -- "$text" "$err"; then why="$why; stderr lacks '$text'"; fi
  if grep -qE "terminate called|Exception raised from|Traceback" "$err"; then why="$why; abort or backtrace"; fi
  if [ -n "$why" ]; then
    echo "FAIL $name: $why: $(head -c 300 "$err")" > "$work/results/$name"
  else
    echo "ok   $name" > "$work/results/$name"
  fi
}
# at most 4 cases at once: each symx start loads LibTorch (about a second)
run_bg() {
  while [ "$(jobs -rp | wc -l)" -ge 4 ]; do wait -n; done
  expect "$@" &
}

# the base run config; cfg NAME SED makes NAME.yaml from it
cat > base.yaml <<EOF
env: {task: widowx_reach, start: fixed, episodes: 3, seed: 1000}
models:
  s: ./m*.pt
plugin_path: [$test_plugins]
plugins:
  - {name: reflect_y, preset: reflection}
  - {name: rotate_base, library: rotation, params: {vectors: [0, 3, 6], angle_index: 9}}
policies:
  base: {candidates: []}
  reflection: {candidates: [reflect_y]}
output: out
threads: 1
figures: false
EOF
cfg() { sed "$2" base.yaml > "$1.yaml"; }
bad() {  # bad NAME SED TEXT: a config variant that `symx run` refuses with exit 1
  cfg "$1" "$2"
  run_bg "cfg_$1" 1 "$3" "$symx" run "$1.yaml" --no-progress -o "out_$1"
}

echo "[${SECONDS}s] == command line"
run_bg cli_none 2 "a subcommand is required" "$symx"
run_bg cli_unknown 2 "unknown subcommand 'frobnicate'" "$symx" frobnicate
run_bg cli_help_unknown 2 "unknown subcommand 'x'" "$symx" help x
run_bg cli_run_noarg 2 "config is required" "$symx" run
run_bg cli_run_extra 2 "not expected: b" "$symx" run a b
run_bg cli_dashdash 1 "--fresh: cannot open file" "$symx" run -- --fresh
run_bg cli_j_abc 2 "--threads: expects an integer 1..256, got 'abc'" "$symx" run base.yaml -j abc
run_bg cli_j_hex 2 "got '0x10'" "$symx" run base.yaml -j 0x10
run_bg cli_o_empty 2 "--output: expected a results folder, got ''" "$symx" run base.yaml -o ''
run_bg cli_policy_twice 2 "--policy base: given twice" "$symx" run base.yaml --policy base --policy base
run_bg cli_policy_empty 2 "--policy: expected a policy name" "$symx" run base.yaml --policy ''
run_bg cli_policy_unknown 1 "--policy zz: no such policy" "$symx" run base.yaml --policy zz
run_bg cli_o_config_dir 1 "config's own folder" "$symx" run base.yaml -o .
run_bg cli_o_file 1 "exists and is not a folder" "$symx" run base.yaml -o m0.pt
run_bg cli_v_states0 2 "--states: expects an integer" "$symx" verify base.yaml --states 0
run_bg cli_v_tol_nan 2 "--tolerance: expects a number 1e-12..1e6, got 'nan'" "$symx" verify base.yaml --tolerance nan
run_bg cli_v_seed_neg 2 "--seed: expects an integer 0..18446744073709551615, got '-1'" "$symx" verify base.yaml --seed -1
run_bg cli_v_seed_big 2 "--seed: expects an integer" "$symx" verify base.yaml --seed 99999999999999999999999
run_bg cli_v_plugin_empty 2 "--plugin: expected a plugin or composition name, got ''" "$symx" verify base.yaml --plugin ''
run_bg cli_v_plugin_unknown 1 "--plugin zz: no such plugin" "$symx" verify base.yaml --plugin zz
run_bg cli_v_model_empty 2 "--model: expected a model file, got ''" "$symx" verify base.yaml --model ''
run_bg cli_v_model_missing 1 "model file not found" "$symx" verify base.yaml --model nope.pt
run_bg cli_v_model_eps 2 "--model-episodes: expects an integer 1..1000, got 'abc'" "$symx" verify base.yaml --model-episodes abc
run_bg cli_train_noarg 2 "config is required" "$symx" train

echo "[${SECONDS}s] == config files"
mkdir -p adir
mkfifo fifo.yaml
printf 'env: {task: widowx_reach}\n---\nenv: {}\n' > two_docs.yaml
printf 'env: {task: "wid\\nowx\\e[31m"}\nplugins:\n  - {name: x, preset: reflection}\n' > escapes.yaml
run_bg file_missing 1 "nope.yaml: cannot open file" "$symx" run nope.yaml
run_bg file_folder 1 "is a folder, not a config file" "$symx" run adir
run_bg file_devzero 1 "config is larger than 16 MiB" "$symx" run /dev/zero
run_bg file_fifo 1 "expected a map" "$symx" run fifo.yaml
run_bg file_two_docs 1 "a second YAML document" "$symx" run two_docs.yaml
run_bg file_escapes_run 1 "got 'wid owx\\x1b[31m'" "$symx" run escapes.yaml
run_bg file_escapes_verify 1 "got 'wid owx\\x1b[31m'" "$symx" verify escapes.yaml

bad ep_zero 's/episodes: 3/episodes: 0/' "env.episodes: expected at least 1 episode"
bad ep_float 's/episodes: 3/episodes: 2.5/' "env.episodes: expected an integer, got '2.5'"
bad ep_huge 's/episodes: 3/episodes: 2000000000/' "558.8 GiB"
bad ep_octal 's/episodes: 3/episodes: 010/' "without a leading 0, got '010'"
bad ep_hex 's/episodes: 3/episodes: 0x3/' "env.episodes: expected an integer, got '0x3'"
bad seed_neg 's/seed: 1000/seed: -1/' "env.seed: expected a non-negative integer, got '-1'"
bad task 's/task: widowx_reach/task: cartpole/' "env.task: expected 'widowx_reach'"
bad start 's/start: fixed/start: random/' "env.start: expected 'fixed' or 'random_base'"
bad batch_neg 's/seed: 1000/seed: 1000, batch: -1/' "env.batch: expected 0"
bad range_rev 's/seed: 1000/seed: 1000, base_range: [1, 0]/' "env.base_range: expected [low, high]"
bad range_nan 's/seed: 1000/seed: 1000, base_range: [.nan, 1]/' "expected a finite number"
bad range_huge 's/seed: 1000/seed: 1000, base_range: [-1e308, 1e308]/' "within the joint limit [-3.2, 3.2]"
bad env_key 's/seed: 1000/seed: 1000, foo: 1/' "env: unknown key 'foo'"
bad threads_big 's/threads: 1/threads: 100000/' "threads: expected 1 to 256 worker threads, got 100000"
bad figures_str 's/figures: false/figures: maybe/' "figures: expected true or false"
bad out_empty 's/output: out/output: ""/' "output: expected a results folder, got ''"
bad out_dot 's/output: out/output: ./' "is the config's own folder"
bad out_file 's/output: out/output: m0.pt/' "exists and is not a folder"
bad models_none 's|s: ./m\*.pt|s: ./zz*.pt|' "no model file matches './zz*.pt'"
bad models_empty 's|s: ./m\*.pt|s: []|' "model set 's' lists no files"
bad models_name 's|s: ./m\*.pt|a b: ./m0.pt|' "invalid model set name 'a b'"
bad models_dup 's|s: ./m\*.pt|s: [./m0.pt, ./m0.pt]|' "two files share the name 'm0'"
bad models_glob_all 's|s: ./m\*.pt|s: ./*|' "not a TorchScript file"
bad plugin_dir_missing 's|plugin_path: .*|plugin_path: [./nope]|' "plugin folder './nope' does not exist"
bad plugin_unknown_lib 's/library: rotation/library: nosuch/' "plugin library 'nosuch' not found"
bad plugin_identity 's/name: rotate_base/name: identity/' "'identity' is built in"
bad plugin_dup 's/name: rotate_base/name: reflect_y/' "two plugins are declared under the name 'reflect_y'"
bad plugin_nul 's/library: rotation/library: "rot\\0ation"/' "plugins[1].library: expected a string without NUL"
bad plugin_isolate 's/library: rotation,/library: rotation, isolate: maybe,/' "isolate: expected true or false"
bad plugin_param 's/angle_index: 9}/angle_index: 9, foo: 1}/' "unknown parameter 'foo'"
bad plugin_param_range 's/preset: reflection}/preset: reflection, params: {obs_negate: [99]}}/' "index 99 is out of range"
bad plugin_param_nan 's/angle_index: 9}/angle_index: 9, angle_deg: nan}/' "parameter 'angle_deg': expected a number"
bad plugin_preset_unknown 's/preset: reflection}/preset: mirror}/' "plugins[0].preset: task widowx_reach has no preset 'mirror'"
bad plugin_preset_library 's/preset: reflection}/preset: reflection, library: rotation}/' "preset 'reflection' is a configuration of library 'reflection', not 'rotation'"
bad plugin_no_indices 's/preset: reflection}/library: reflection}/' "parameter 'obs_negate' is required"
bad policy_undeclared 's/candidates: \[reflect_y\]/candidates: [zz]/' "policy names undeclared plugin 'zz'"
bad policy_empty_comp 's/candidates: \[reflect_y\]/candidates: [[]]/' "a composition needs at least one plugin"
bad policy_choose 's/candidates: \[reflect_y\]/candidates: [reflect_y], choose: max/' "expected 'value', 'average', 'average_unclipped' or 'q'"
bad policy_models_unknown 's/candidates: \[reflect_y\]/candidates: [reflect_y], models: [zz]/' "unknown model set 'zz'"
bad policy_models_none 's/candidates: \[reflect_y\]/candidates: [reflect_y], models: []/' "expected at least one model set"
bad policy_no_candidates 's/candidates: \[reflect_y\]/choose: value/' "missing required key 'candidates'"
bad baseline_unknown 's/threads: 1/threads: 1\nbaseline: zz/' "baseline: no policy named 'zz'"

echo "[${SECONDS}s] == models"
printf 'hello\n' > text.pt
: > empty.pt
head -c 1000 m0.pt > trunc.pt
python3 -c "
d = bytearray(open('m0.pt', 'rb').read()); d[len(d) // 2] ^= 0xff; open('flip.pt', 'wb').write(d)"
ln -s loop_b.pt loop_a.pt
ln -s loop_a.pt loop_b.pt
for m in text empty trunc flip loop_a; do
  sed "s|s: ./m\*.pt|s: ./$m.pt|" base.yaml > "model_$m.yaml"
done
run_bg model_text 1 "text.pt: not a TorchScript file (text" "$symx" run model_text.yaml --no-progress -o out_mt
run_bg model_empty 1 "empty.pt: not a TorchScript file (empty, 0 bytes)" "$symx" run model_empty.yaml --no-progress -o out_me
run_bg model_truncated 1 "trunc.pt: not a TorchScript file (truncated or damaged" "$symx" run model_trunc.yaml --no-progress -o out_mtr
run_bg model_flipped 1 "fails its CRC check" "$symx" run model_flip.yaml --no-progress -o out_mf
run_bg model_symlink_loop 1 "no model file matches './loop_a.pt'" "$symx" run model_loop_a.yaml --no-progress -o out_ml
run_bg verify_model_text 1 "text.pt: not a TorchScript file" "$symx" verify base.yaml --model text.pt

echo "[${SECONDS}s] == plugin libraries"
mkdir -p libs
lib="$build/lib/symx/plugins/libsymx_reflection.so"
head -c 2000 "$lib" > libs/libsymx_cut.so
printf 'not elf\n' > libs/libsymx_text.so
cp /bin/true libs/libsymx_exe.so
mkdir -p libs/libsymx_folder.so
for l in cut text exe folder; do
  sed "s|plugin_path: .*|plugin_path: [./libs]|; s/library: rotation/library: $l/" base.yaml > "lib_$l.yaml"
done
mkdir -p open && chmod 777 open && cp "$lib" open/
sed "s|plugin_path: .*|plugin_path: [./open]|" base.yaml > lib_world.yaml
run_bg lib_truncated 1 "not a valid shared library (a loadable segment past the end of the 2000-byte file)" "$symx" run lib_cut.yaml --no-progress -o out_lc
run_bg lib_text 1 "not a shared library (no ELF header)" "$symx" run lib_text.yaml --no-progress -o out_lt
run_bg lib_executable 1 "entry symbol 'symx_plugin_entry' not found" "$symx" run lib_exe.yaml --no-progress -o out_lx
run_bg lib_folder 1 "plugin library 'folder' not found" "$symx" run lib_folder.yaml --no-progress -o out_lf
run_bg lib_world_writable 1 "which is writable by others" "$symx" run lib_world.yaml --no-progress -o out_lw
run_bg plugins_lists_broken 0 "" env SYMX_PLUGIN_PATH="$work/libs" "$symx" plugins
wait
if ! grep -q "cut .*unusable: .*not a valid shared library" results/plugins_lists_broken.out; then
  echo "FAIL plugins_lists_broken: the truncated library is not listed as unusable" > results/plugins_lists_broken
fi

echo "[${SECONDS}s] == signals, resume, concurrent runs"
sed 's/episodes: 3/episodes: 400/; s/threads: 1/threads: 2/' base.yaml > long.yaml
"$symx" run long.yaml --no-progress -o fresh > /dev/null 2>&1
# signal mid-run, once the run has said how many jobs it has (a signal before
# main, while the dynamic loader maps LibTorch, kills as the signal does)
started() {  # started FILE: waits until the run prints its job count
  for _ in $(seq 900); do grep -q "jobs (" "$1" 2> /dev/null && return 0; sleep 0.1; done
  return 1
}
for sig in INT TERM; do
  name="signal_$sig"
  rm -rf "out_$name"
  env --default-signal=INT "$symx" run long.yaml --no-progress -o "out_$name" > "results/$name.out" 2> "results/$name.err" &
  pid=$!
  started "results/$name.out"
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  if [ "$rc" != 130 ] || [ "$(wc -l < "results/$name.err")" != 1 ] || ! grep -q "interrupted; .* resume with: symx run" "results/$name.err"; then
    echo "FAIL $name: exit $rc: $(cat "results/$name.err")" > "results/$name"
  else
    "$symx" run long.yaml --no-progress -o "out_$name" > /dev/null 2>&1
    if cmp -s fresh/episodes.csv "out_$name/episodes.csv" && same_summary fresh/summary.json "out_$name/summary.json"; then
      echo "ok   $name" > "results/$name"
    else
      echo "FAIL $name: resumed results differ from a fresh run" > "results/$name"
    fi
  fi
done
rm -rf out_kill
"$symx" run long.yaml --no-progress -o out_kill > out_kill.txt 2>&1 &
pid=$!
started out_kill.txt
kill -KILL "$pid"
wait "$pid" 2> /dev/null
# and a temporary a killed writer left (pid 2^22 + 1 is above pid_max's default)
touch out_kill/jobs/s__m0__base.csv.tmp.4194305.1.0
"$symx" run long.yaml --no-progress -o out_kill > /dev/null 2>&1
if cmp -s fresh/episodes.csv out_kill/episodes.csv && ! ls out_kill/jobs | grep -q '\.tmp\.'; then
  echo "ok   sigkill_rerun" > results/sigkill_rerun
else
  echo "FAIL sigkill_rerun: rerun after SIGKILL differs or left temporaries" > results/sigkill_rerun
fi
# a resume after each setting changes gives what a fresh run gives
change() {
  local name=$1
  sed "$2" long.yaml > "change_$name.yaml"
  "$symx" run "change_$name.yaml" --no-progress -o "fresh_$name" > /dev/null 2>&1
  rm -rf "resumed_$name" && cp -r fresh "resumed_$name"
  "$symx" run "change_$name.yaml" --no-progress -o "resumed_$name" > /dev/null 2>&1
  if cmp -s "fresh_$name/episodes.csv" "resumed_$name/episodes.csv" &&
     same_summary "fresh_$name/summary.json" "resumed_$name/summary.json"; then
    echo "ok   resume_after_$name" > "results/resume_after_$name"
  else
    echo "FAIL resume_after_$name: results differ from a fresh run" > "results/resume_after_$name"
  fi
}
change seed 's/seed: 1000/seed: 1001/'
change batch 's/seed: 1000/seed: 1000, batch: 7/'
# another run holds the folder's lock
mkdir -p busy && echo "pid 1: symx run other.yaml" > busy/.lock
flock busy/.lock sleep 30 &
pid=$!
sleep 0.2
expect concurrent_run 1 "busy: in use by another run (pid 1: symx run other.yaml)" "$symx" run base.yaml --no-progress -o busy
kill "$pid"

echo "[${SECONDS}s] == full disk and read-only folders"
mkdir -p full ro_src ro
if mount -t tmpfs -o size=300k tmpfs full 2> /dev/null; then
  mounts+=("$work/full")
  sed 's/episodes: 3/episodes: 10/' base.yaml > small.yaml
  "$symx" run small.yaml --no-progress -o full/out > /dev/null 2>&1
  sed 's/episodes: 3/episodes: 400/' base.yaml > big.yaml
  expect full_disk_run 1 "No space left on device" "$symx" run big.yaml --no-progress -o full/out
  if grep -q "episodes: 10$" full/out/config.resolved.yaml && [ "$(wc -l < full/out/episodes.csv)" = 41 ] &&
     ! ls -a full/out | grep -q '\.tmp\.'; then
    echo "ok   full_disk_keeps_previous_set" > results/full_disk_keeps_previous_set
  else
    echo "FAIL full_disk_keeps_previous_set: the folder mixes two runs or holds temporaries" > results/full_disk_keeps_previous_set
  fi
  cat > full_train.yaml <<EOF
{task: widowx_reach, start: fixed, seeds: [0], steps: 200, ensemble: 1, threads: 1, output: full/models, eval_episodes: 0}
EOF
  dd if=/dev/zero of=full/filler bs=1k count=400 2> /dev/null
  expect full_disk_train 1 "No space left on device" "$symx" train full_train.yaml
  umount "$work/full" && mounts=()
else
  echo "ok   full_disk_run (skipped: mount not permitted)" > results/full_disk_run
fi
"$symx" run base.yaml --no-progress -o ro_src/out > /dev/null 2>&1
if mount --bind ro_src ro 2> /dev/null && mount -o remount,ro,bind ro 2> /dev/null; then
  mounts+=("$work/ro")
  mkdir -p ro_src/models
  printf '{task: widowx_reach, start: fixed, seeds: [0], steps: 200, ensemble: 1, threads: 1, output: ro/models, eval_episodes: 0}\n' > ro_train.yaml
  expect readonly_resume 1 "Read-only file system" "$symx" run base.yaml --no-progress -o ro/out
  expect readonly_new_folder 1 "ro/new: cannot create the results folder: Read-only file system" "$symx" run base.yaml --no-progress -o ro/new
  expect readonly_train 1 "output: cannot write to folder" "$symx" train ro_train.yaml
  umount "$work/ro" && mounts=()
else
  echo "ok   readonly_resume (skipped: mount not permitted)" > results/readonly_resume
fi

echo "[${SECONDS}s] == train"
tcfg() { printf '%s\n' "$2" > "train_$1.yaml"; }
T='task: widowx_reach\nstart: fixed\nseeds: [0]\nsteps: 200\nensemble: 1\nthreads: 1\noutput: tout\neval_episodes: 0'
tbad() { printf "$T\n" | sed "$2" > "train_$1.yaml"; run_bg "train_$1" 1 "$3" "$symx" train "train_$1.yaml"; }
tbad seeds_wrap 's/seeds: \[0\]/seeds: {first: 18446744073709551615, count: 2}/' "runs past the largest seed"
tbad seeds_dup 's/seeds: \[0\]/seeds: [1, 1]/' "expected distinct seeds"
tbad seeds_neg 's/seeds: \[0\]/seeds: [-1]/' "expected a non-negative integer"
tbad grad0 's/eval_episodes: 0/eval_episodes: 0\nhyperparameters: {max_grad_norm: 0}/' "expected a norm > 0"
tbad lr_nan 's/eval_episodes: 0/eval_episodes: 0\nhyperparameters: {learning_rate: .nan}/' "expected a finite number"
tbad steps_zero 's/steps: 200/steps: 0/' "expected a positive number of environment steps"
tbad range_huge 's/start: fixed/start: random_base\nbase_range: [-1e300, 1e300]/' "within the joint limit"
tbad out_file 's/output: tout/output: m0.pt/' "is a file"
tbad unknown_key 's/threads: 1/threads: 1\nfoo: 1/' "unknown key 'foo'"
tbad task 's/task: widowx_reach/task: x/' "expected 'widowx_reach'"
printf "$T\n" | sed 's/steps: 200/steps: 4000000/; s/seeds: \[0\]/seeds: [0, 1]/; s/ensemble: 1/ensemble: 2/' > train_long.yaml
wait
for sig in INT TERM; do
  name="train_signal_$sig"
  rm -rf tout
  env --default-signal=INT "$symx" train train_long.yaml > /dev/null 2> "results/$name.err" &
  pid=$!
  # signal it once it runs main (the output folder exists), not while LibTorch still maps:
  # a signal before main ends the process as the signal does (docs/reliability.md)
  for _ in $(seq 600); do [ -d tout ] && break; sleep 0.1; done
  sleep 0.5
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  if [ "$rc" = 130 ] && [ "$(wc -l < "results/$name.err")" = 1 ] && grep -q "interrupted; 0 of 2 models" "results/$name.err" &&
     [ -z "$(ls -A tout)" ]; then
    echo "ok   $name" > "results/$name"
  else
    echo "FAIL $name: exit $rc, files: $(ls tout | head -3): $(cat "results/$name.err")" > "results/$name"
  fi
done

verdicts() { for f in results/*; do case "$f" in *.err | *.out) ;; *) cat "$f" ;; esac; done; }
verdicts | sort
total=$(verdicts | wc -l)
failed=$(verdicts | grep -c "^FAIL")
echo "fault corpus: $total cases, $failed failed"
[ "$failed" = 0 ]
