#!/usr/bin/env bash
# Reruns Experiments 1 and 2 on the 200 shipped models and compares summary.json
# and episodes.csv (the checkout's path replaced by <root>) with the digests in
# tests/data/experiment_digests.txt. episodes.csv is hashed byte for byte in
# the columns the digests were taken with (through mean_value_gap);
# summary.json without its "provenance" object (date, times, commit: different
# every run), in a canonical form: parsed and written back by Python's json
# (indent 2, keys in file order; numbers as the shortest text that reads back
# to the same double, so no digit of a result is lost). The digests were taken
# on main at 1e53c2a before tasks became a registry (docs/tasks.md), and
# re-taken in this canonical form on b9b594d, before provenance was added. A
# refactor of the engine must keep them; a change that means to alter results
# updates the digests and says why.
#
# Each file has one digest per set of OpenBLAS kernels (OpenBLAS picks its
# kernels by CPU, and their float sums differ): the third column names the
# kernels. Haswell's (also Zen's) were taken on an AMD EPYC, SkylakeX's on an
# Intel Xeon (2026-12-14, evening, main at 705292b); on 2026-12-15 the Xeon gave
# the AMD EPYC's digests with OPENBLAS_CORETYPE=Haswell and =Zen, so every set
# can be checked on one machine that has its instructions.
#   bash scripts/check_experiments_unchanged.sh [--kernels NAME|all] [BUILD_DIR]
# Without --kernels: the kernels OpenBLAS picks here (summary.json's
# provenance names them). --kernels NAME: OPENBLAS_CORETYPE=NAME. --kernels all:
# every set in the file this CPU can run. About 30 s a set on 2 cores. ctest
# runs it with --kernels Haswell (test experiments_unchanged).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
digests="$root/tests/data/experiment_digests.txt"
kernels=""
if [ "${1:-}" = --kernels ]; then
  kernels=${2:?--kernels: expected a kernel set (e.g. Haswell, SkylakeX) or all}
  shift 2
fi
build=${1:-$root/build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# summary.json: drop "provenance", write back canonically; episodes.csv: the
# columns up to mean_value_gap, byte for byte (the columns after it, steps,
# first_success_step, view_share and start_*, came later: tests check them)
canonical() {
  if [ "$1" = summary.json ]; then
    /usr/bin/python3 -c 'import json, sys
s = json.load(sys.stdin)
s.pop("provenance", None)
sys.stdout.write(json.dumps(s, indent=2, ensure_ascii=False) + "\n")'
  else
    /usr/bin/python3 -c 'import csv, io, sys
rows = list(csv.reader(io.StringIO(sys.stdin.read(), newline="")))
keep = rows[0].index("mean_value_gap") + 1
out = io.StringIO(newline="")
csv.writer(out, lineterminator="\n").writerows(row[:keep] for row in rows)
sys.stdout.write(out.getvalue())'
  fi
}
source "$root/scripts/openblas_kernels.sh"  # kernels_run_here
status=0
check() {  # $1: OPENBLAS_CORETYPE ("" for OpenBLAS's own choice)
  local core=$1
  for e in 1 2; do
    env ${core:+OPENBLAS_CORETYPE=$core} "$build/bin/symx" run --no-progress --no-figures --fresh \
      -o "$out/experiment$e" "$root/configs/experiment$e.yaml" > "$out/experiment$e.log"
    # the kernels that ran: the word of OpenBLAS's config that names a set in the file
    local config used=""
    config=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["provenance"]["machine"]["blas"])' \
      "$out/experiment$e/summary.json")
    for name in $(awk '{print $3}' "$digests" | tr ',' ' '); do
      if [[ " $config " == *" $name "* ]]; then used=$name; fi
    done
    for f in summary.json episodes.csv; do
      local got want
      got=$(sed "s#$root#<root>#g" "$out/experiment$e/$f" | canonical "$f" | sha256sum | cut -d' ' -f1)
      want=$(awk -v k="experiment$e/$f" -v u="$used" '$1 == k && ("," $3 ",") ~ ("," u ",") {print $2}' "$digests")
      if [ -z "$used" ]; then
        # kernels of a name the file does not know (a newer CPU's, which may share another's code)
        local kind
        kind=$(awk -v k="experiment$e/$f" -v d="$got" '$1 == k && $2 == d {print $3}' "$digests")
        if [ -n "$kind" ]; then
          echo "experiment$e/$f: unchanged (the $kind kernels' digest; OpenBLAS: $config)"
        else
          echo "experiment$e/$f: CHANGED or new kernels (sha256 $got; OpenBLAS: $config; no digest for them)"
          status=1
        fi
      elif [ "$got" = "$want" ]; then
        echo "experiment$e/$f: unchanged ($used kernels)"
      else
        echo "experiment$e/$f: CHANGED on $used kernels (sha256 $got, expected $want)"
        status=1
      fi
    done
  done
}
if [ "$kernels" = all ]; then
  for set in $(awk '{print $3}' "$digests" | sort -u); do
    core=${set%%,*}
    if kernels_run_here "$core"; then check "$core"; else echo "$core kernels: not on this CPU, skipped"; fi
  done
elif [ -n "$kernels" ]; then
  known=$(awk '{print $3}' "$digests" | tr ',' '\n' | sort -u | tr '\n' ' ')
  if [[ " $known " != *" $kernels "* ]]; then
    echo "--kernels: expected all or one of: ${known% }; got '$kernels'" >&2
    exit 2
  fi
  if ! kernels_run_here "$kernels"; then
    echo "$kernels kernels: this CPU lacks their instructions"
    exit 77  # ctest: skipped
  fi
  check "$kernels"
else
  check ""
fi
exit $status
