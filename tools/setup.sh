#!/usr/bin/env bash
# Installs the Debian packages hmpc builds with (only those missing), then configures and builds.
# Idempotent: with everything installed and built it only checks and returns.
#
#   tools/setup.sh [BUILD_DIR] [extra cmake arguments...]     (default BUILD_DIR: build)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${1:-"$root/build"}
shift || true

packages=(cmake g++ libeigen3-dev libompl-dev libboost-serialization-dev libboost-filesystem-dev
          libboost-system-dev libfcl-dev libccd-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev python3-dev pybind11-dev python3-numpy
          python3-pytest clang-format)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
fi

if [ ! -f "$build_dir/CMakeCache.txt" ] || (($#)); then
  # The Python package is built for Debian's interpreter, the one that python3-numpy and
  # python3-pytest belong to (a python3 earlier on PATH, from pyenv or a venv, may not see them).
  python=()
  [[ -x /usr/bin/python3 && " $* " != *" -DPython3_EXECUTABLE="* ]] &&
    python=(-DPython3_EXECUTABLE=/usr/bin/python3)
  cmake -S "$root" -B "$build_dir" "${python[@]}" "$@"
fi
cmake --build "$build_dir" -j"$(nproc)"
