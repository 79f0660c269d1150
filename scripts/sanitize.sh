#!/usr/bin/env bash
# Builds the test suite with -fsanitize=address,undefined into ./build-asan (no
# benchmarks) and runs it; any sanitizer report fails the test that hit it.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSYMX_SANITIZE=ON \
  -DSYMX_BUILD_BENCHMARKS=OFF "$@" > build-asan.configure.log 2>&1 || { cat build-asan.configure.log; exit 1; }
cmake --build build-asan -j2
# LibTorch is not instrumented and keeps its allocations to exit: leaks are
# not ours to judge; everything else (overflows, use after free, UB) aborts.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cd build-asan
ctest --output-on-failure -j2 --timeout 1800
