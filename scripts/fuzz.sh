#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang into ./build-fuzz and runs
# each for a bounded time (default 60 s; first argument overrides) from its
# seed corpus in fuzz/corpus/<name>/. A crash, leak-free abort or timeout
# fails the script and leaves the input in build-fuzz/findings/<name>/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSYMX_BUILD_FUZZERS=ON \
  -DSYMX_BUILD_TESTS=OFF -DSYMX_BUILD_BENCHMARKS=OFF "$@" > build-fuzz.configure.log 2>&1 \
  || { cat build-fuzz.configure.log; exit 1; }
cmake --build build-fuzz -j2 --target symx_fuzzers
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
shopt -s nullglob
targets=(build-fuzz/bin/fuzz_*)
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz: no fuzz targets built" >&2
  exit 1
fi
for target in "${targets[@]}"; do
  name="$(basename "$target")"; name="${name#fuzz_}"
  work="build-fuzz/corpus/$name"; findings="build-fuzz/findings/$name"
  rm -rf "$work"; mkdir -p "$work" "$findings"
  [ -d "fuzz/corpus/$name" ] && cp -r "fuzz/corpus/$name/." "$work/"
  echo "fuzz: $name for ${seconds} s"
  if ! "$target" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
       -artifact_prefix="$findings/" -print_final_stats=1 > "build-fuzz/$name.log" 2>&1; then
    echo "fuzz: $name FAILED; input in $findings, log build-fuzz/$name.log" >&2
    tail -40 "build-fuzz/$name.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::new_units_added" "build-fuzz/$name.log" | tr '\n' ' '
    echo
  fi
done
exit $status
