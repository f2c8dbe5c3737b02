#!/usr/bin/env bash
# Fails if a C++ source of the project is not formatted as .clang-format says.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
if ! command -v clang-format >/dev/null; then
  echo "format: clang-format not found (tools/setup.sh installs it)" >&2
  exit 1
fi
mapfile -t files < <(git ls-files '*.h' '*.cc' '*.cc.in' 2>/dev/null | grep -v '\.in$' || true)
[ ${#files[@]} -eq 0 ] && mapfile -t files < <(find geometry planning mpc scenarios tests tools \
  -name '*.h' -o -name '*.cc')
clang-format --dry-run --Werror "${files[@]}"
echo "format: ok (${#files[@]} files)"
