#!/usr/bin/env bash
# The CI gate: the README's test command with warnings as errors, the source checks, and a
# sanitizer build that runs the unit tests.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"

echo "== build with warnings as errors, run the whole test suite"
tools/setup.sh build-ci -DCMAKE_BUILD_TYPE=Release -DHMPC_WARNINGS_AS_ERRORS=ON
# The README's plotting example is tested too; it needs Matplotlib, which the build does not.
dpkg-query -W -f='${Status}' python3-matplotlib 2>/dev/null | grep -q "install ok installed" ||
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-matplotlib
# The Python package's tests must be there (setup.sh installs what they need).
ctest --test-dir build-ci -N -L python | grep -q "Total Tests: [1-9]"
ctest --test-dir build-ci --output-on-failure -j2

echo "== layering and format checks"
tools/ci/check_layering.sh
tools/ci/check_format.sh

echo "== sanitizer build (address, undefined), unit tests"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHMPC_WARNINGS_AS_ERRORS=ON \
  -DHMPC_SANITIZE=address,undefined -DHMPC_BUILD_BENCHMARKS=OFF
cmake --build build-asan -j2
ctest --test-dir build-asan --output-on-failure -j2 -L unit
