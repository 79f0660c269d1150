#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs every test (this is what CI runs):
#   1. the suite on the Release build (build/),
#   2. the same suite built with -fsanitize=address,undefined (build-asan/, scripts/sanitize.sh),
#   3. every libFuzzer target for a bounded time (build-fuzz/, scripts/fuzz.sh; SYMX_FUZZ_SECONDS, default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
mkdir -p build
(cd build && ctest --output-on-failure -j2 --timeout 900) 2>&1 | tee build/ctest.log
echo "test: sanitizer build (ASan + UBSan)"
bash scripts/sanitize.sh 2>&1 | tee build/ctest-asan.log
echo "test: fuzz targets, ${SYMX_FUZZ_SECONDS:-60} s each"
bash scripts/fuzz.sh "${SYMX_FUZZ_SECONDS:-60}"
# one closing line over both suites (ctest prints "... tests failed out of N" per suite)
passed=0; failed=0
for log in build/ctest.log build/ctest-asan.log; do
  line="$(grep -E 'tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -1)"
  total="$(sed -E 's/.*out of ([0-9]+).*/\1/' <<< "$line")"
  bad="$(sed -E 's/.*tests passed, ([0-9]+) tests? failed.*/\1/' <<< "$line")"
  passed=$((passed + total - bad)); failed=$((failed + bad))
done
echo "test: Release and ASan+UBSan suites, fuzz targets clean"
echo "${passed} passed, ${failed} failed"
