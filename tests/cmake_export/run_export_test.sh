#!/usr/bin/env bash
# Installs the build tree BUILD_DIR into a fresh prefix, builds tests/cmake_export against it with
# find_package(hmpc), and runs the consumer (a planning query) on a scenario of the suite.
#   run_export_test.sh SOURCE_DIR BUILD_DIR [PYTHON]
set -euo pipefail
source_dir=$1
build_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/tests/cmake_export" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
# The headers sit under include/hmpc/ alone, as the sources include them, without the internal ones.
test "$(ls "$work/prefix/include")" = hmpc
test -f "$work/prefix/include/hmpc/tools/query/query.h"
test -f "$work/prefix/include/hmpc/mpc/miqp/face_branch_and_bound.h"
test -z "$(find "$work/prefix/include" -path '*/internal/*' -print -quit)"
# Everything below runs outside the checkout, on the installed files only.
cd "$work"
scenarios=$work/prefix/share/hmpc/scenarios
test -f "$scenarios/FORMAT.md"
# The consumer plans the seed's query through the installed library; it exits 0 only when the
# goal is reached safely, and must report zero collisions.
"$work/build/consumer" "$scenarios/paper_box.yaml" | tee "$work/consumer.txt"
grep -q "^paper_box: reached in [0-9]* steps, .* 0 sample, 0 segment and 0 flown-path collisions, 0 limit violations$" \
  "$work/consumer.txt"
# A file that is not there: the message names it, exit 2.
status=0
"$work/build/consumer" "$work/absent.yaml" 2>"$work/consumer.err" || status=$?
test "$status" -eq 2
grep -q "absent.yaml" "$work/consumer.err"
# The README's quick start from the prefix.
test -x "$work/prefix/bin/hmpc"
"$work/prefix/bin/hmpc" model --json >/dev/null
"$work/prefix/bin/hmpc" check "$scenarios/u_shape.yaml" >/dev/null
"$work/prefix/bin/hmpc" plan "$scenarios/u_shape.yaml" --quiet --out result.json --csv traj.csv \
  --svg plot.svg >/dev/null
test -s result.json && test -s traj.csv && test -s plot.svg
# The Python package, when the build has one: installed into the prefix's site-packages and
# importable from there alone.
if [ -d "$build_dir/python/hmpc" ]; then
  python=${3:?the Python interpreter the package was built for}
  module=$(find "$work/prefix" -name '_hmpc*.so' -print -quit)
  test -n "$module"
  status=$(cd "$work" && PYTHONPATH=$(dirname "$(dirname "$module")") "$python" -c \
    "import hmpc; print(hmpc.plan('$source_dir/scenarios/paper_box.yaml').status)")
  test "$status" = reached
fi
