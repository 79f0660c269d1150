#!/usr/bin/env bash
# The published tables come back: every run that README.md's and
# docs/results.md's generated tables come from (docs/results.md, "Checking the
# tables"), made fresh on the shipped models, and scripts/check_results_docs.py
# on them. On OpenBLAS's Haswell kernels, the ones the tables were made with
# (OPENBLAS_CORETYPE=Haswell: any CPU with AVX2 and FMA; exit 77, skipped,
# without them); the timing table is a measurement and is not compared.
# usage: published_tables_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
source "$src/scripts/openblas_kernels.sh"
require_haswell_kernels
work=$(mktemp -d /tmp/symx_tables_XXXXXX)
trap 'rm -rf "$work"' EXIT
run() {  # NAME CONFIG [ARGS...]
  local name=$1 config=$2
  shift 2
  OPENBLAS_CORETYPE=Haswell "$build/bin/symx" run "$src/configs/$config.yaml" "$@" --no-figures --no-progress \
    -o "$work/results/$name" > "$work/$name.log" 2>&1 || { cat "$work/$name.log"; exit 1; }
}
for c in experiment1 experiment2 pendulum reacher reacher_full_circle; do run "$c" "$c"; done
run experiment1_paper experiment1 --policy base --policy rotation --policy reflection
/usr/bin/python3 "$src/scripts/check_results_docs.py" --results "$work/results" --skip-table timing \
  "$src/README.md" "$src/docs/results.md"
