#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs every test (this is what CI runs):
#   1. the suite on the Release build (build/),
#   2. the same suite built with -fsanitize=address,undefined (build-asan/, scripts/sanitize.sh),
#   3. every libFuzzer target for a bounded time (build-fuzz/, scripts/fuzz.sh; SYMX_FUZZ_SECONDS, default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure -j2 --timeout 900)
echo "test: sanitizer build (ASan + UBSan)"
bash scripts/sanitize.sh
echo "test: fuzz targets, ${SYMX_FUZZ_SECONDS:-60} s each"
bash scripts/fuzz.sh "${SYMX_FUZZ_SECONDS:-60}"
