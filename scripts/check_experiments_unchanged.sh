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
# updates the digests and says why. Each file has one digest per CPU kind it
# was taken on (OpenBLAS chooses its kernels by CPU, and their float sums
# differ): the AMD EPYC ones above, and those of an Intel Xeon (OpenBLAS's
# SkylakeX kernels), taken on 2026-12-14 (evening) with main at 705292b and unchanged
# since. Not part of ctest: another CPU may give other digests.
#   bash scripts/check_experiments_unchanged.sh [BUILD_DIR]     (about 90 s on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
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
for e in 1 2; do
  "$build/bin/symx" run --no-progress --no-figures --fresh -o "$out/experiment$e" \
    "$root/configs/experiment$e.yaml" > "$out/experiment$e.log"
  for f in summary.json episodes.csv; do
    # one accepted digest per CPU kind (OpenBLAS picks its kernels by CPU: float sums differ)
    wants=$(awk -v k="experiment$e/$f" '$1 == k {print $2}' "$root/tests/data/experiment_digests.txt")
    got=$(sed "s#$root#<root>#g" "$out/experiment$e/$f" | canonical "$f" | sha256sum | cut -d' ' -f1)
    if printf '%s\n' "$wants" | grep -qx "$got"; then
      echo "experiment$e/$f: unchanged"
    else
      echo "experiment$e/$f: CHANGED (sha256 $got, expected one of: $(echo $wants))"
      status=1
    fi
  done
done
exit $status
