#!/usr/bin/env bash
# Installs the build tree BUILD_DIR into a fresh prefix, builds tests/cmake_export against it with
# find_package(hmpc), and runs the consumer (a planning query) on a scenario of the suite.
#   run_export_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1
build_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/tests/cmake_export" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
# The consumer plans the seed's query through the installed library; it exits 0 only when the
# goal is reached, and must report zero collisions.
"$work/build/consumer" "$source_dir/scenarios/paper_box.yaml" | tee "$work/consumer.txt"
grep -q "^paper_box: reached in [0-9]* steps, .* 0 sample, 0 segment and 0 flown-path collisions, 0 limit violations$" \
  "$work/consumer.txt"
test -x "$work/prefix/bin/hmpc"
"$work/prefix/bin/hmpc" model --json >/dev/null
