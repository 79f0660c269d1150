#!/usr/bin/env bash
# The plugin SDK as a third party meets it: install symx into a temporary
# prefix, build examples/wrist_roll outside the tree with find_package(symx),
# export a model from plain PyTorch, then load the plugin through YAML, verify
# it and run it with the installed symx.
# usage: sdk_out_of_tree_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d /tmp/symx_sdk_XXXXXX)
trap 'rm -rf "$work"' EXIT

echo "== install into $work/prefix"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/include/symx/plugin_sdk.h"
test -f "$work/prefix/lib/cmake/symx/symxConfig.cmake"
test -f "$work/prefix/lib/symx/plugins/libsymx_reflection.so"

echo "== build the example out of tree"
cp -r "$src/examples/wrist_roll" "$work/wrist_roll"
cmake -S "$work/wrist_roll" -B "$work/wrist_roll/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/wrist_roll/build" > "$work/build.log"
test -f "$work/wrist_roll/build/libsymx_wrist_roll.so"
# only the entry point is exported
nm -D --defined-only "$work/wrist_roll/build/libsymx_wrist_roll.so" | grep -q " symx_plugin_entry$"

echo "== a model exported from plain PyTorch"
/usr/bin/python3 "$src/models/export_example.py" "$work/wrist_roll/model.pt"

symx="$work/prefix/bin/symx"
cd "$work/wrist_roll"
echo "== symx plugins"
"$symx" plugins wrist_roll.yaml | tee "$work/plugins.txt"
grep -q "wrist_roll     abi 1  params \[index\]" "$work/plugins.txt"

echo "== symx verify"
"$symx" verify wrist_roll.yaml --states 300 --clip-states 50 | tee "$work/verify.txt"
grep -q "^wrist: PASS" "$work/verify.txt"
grep -q "^wrist+reflect_y: PASS" "$work/verify.txt"

echo "== symx run"
"$symx" run wrist_roll.yaml --no-progress | tee "$work/run.txt"
grep -q "wrist_and_mirror" "$work/run.txt"
test "$(wc -l < results/episodes.csv)" -eq $((1 + 3 * 20))

echo "== a bad parameter is a one-line error"
sed -i 's/index: 13/index: 99/' wrist_roll.yaml
status=0
"$symx" verify wrist_roll.yaml 2> "$work/err.txt" || status=$?
test "$status" -eq 1   # an error, not a failed verification (3)
grep -q "parameter 'index': index 99 is out of range for dimension 15" "$work/err.txt"
test "$(wc -l < "$work/err.txt")" -eq 1
echo "sdk out-of-tree: ok"
