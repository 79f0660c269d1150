#!/usr/bin/env bash
# The shipped reacher models come back from `symx train`: seeds 0 and 98 of
# configs/train_reacher.yaml (1M steps each), trained here as an ensemble of
# two on one thread, are byte for byte models/reacher's .pt files and training
# logs, which were trained in ensembles of 50 on an AMD EPYC. OpenBLAS picks
# its kernels by CPU and their sums round differently, so the run asks for the
# kernels they were trained on (OPENBLAS_CORETYPE=Haswell, which any CPU with
# AVX2 and FMA runs); exit 77 (skipped) without them. (models/exp1 and
# models/random were trained by trainer 1.0.0, which this trainer is not.)
# usage: retrain_shipped_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
source "$src/scripts/openblas_kernels.sh"
require_haswell_kernels
work=$(mktemp -d /tmp/symx_retrain_XXXXXX)
trap 'rm -rf "$work"' EXIT
sed -e 's/^seeds: .*/seeds: [0, 98]/' -e 's/^ensemble: .*/ensemble: 2/' -e 's/^threads: .*/threads: 1/' \
  -e "s#^output: .*#output: $work/out#" "$src/configs/train_reacher.yaml" > "$work/train.yaml"
grep -q '^seeds: \[0, 98\]' "$work/train.yaml"
OPENBLAS_CORETYPE=Haswell "$build/bin/symx" train "$work/train.yaml" --no-progress > "$work/train.log" 2>&1 ||
  { cat "$work/train.log"; exit 1; }
grep -q 'native engine' "$work/train.log" || { cat "$work/train.log"; exit 1; }
grep -q 'Haswell' "$work/out/a2c_seed000.json"  # the sidecar names the kernels that ran
status=0
for seed in 000 098; do
  for ext in pt csv; do
    if cmp -s "$work/out/a2c_seed$seed.$ext" "$src/models/reacher/a2c_seed$seed.$ext"; then
      echo "a2c_seed$seed.$ext: the shipped bytes"
    else
      echo "a2c_seed$seed.$ext: DIFFERS from models/reacher/a2c_seed$seed.$ext"
      status=1
    fi
  done
done
exit $status
