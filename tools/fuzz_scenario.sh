#!/usr/bin/env bash
# Fuzzes the scenario loader (scenarios/load_scenario.h) with libFuzzer for a bounded time.
#
#   tools/fuzz_scenario.sh [seconds]      default 300
#
# Configures a separate clang build (build-fuzz/, or $HMPC_FUZZ_BUILD_DIR) with libFuzzer
# coverage and AddressSanitizer + UndefinedBehaviorSanitizer in every library, builds only
# load_scenario_fuzzer, seeds a corpus from scenarios/*.yaml and runs until the time is up.
# Exit status 0: no crash, leak, sanitizer report or timeout; otherwise libFuzzer's status, with
# the reproducer in build-fuzz/fuzz/artifacts/ (rerun it: build-fuzz/tests/fuzz/load_scenario_fuzzer
# FILE). Not part of ctest. Needs clang-14 and libclang-rt-14-dev.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-300}"
build="${HMPC_FUZZ_BUILD_DIR:-${root}/build-fuzz}"
jobs="${HMPC_FUZZ_BUILD_JOBS:-2}"
cxx="${HMPC_FUZZ_CXX:-$(command -v clang++-14 || command -v clang++)}"

if [[ ! "${seconds}" =~ ^[0-9]+$ ]] || (( seconds < 1 )); then
  echo "usage: $0 [seconds >= 1]" >&2
  exit 2
fi

cmake -S "${root}" -B "${build}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="${cxx}" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" \
  -DHMPC_SANITIZE=address,undefined \
  -DHMPC_BUILD_FUZZERS=ON \
  -DHMPC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "${build}" --target load_scenario_fuzzer -j "${jobs}"

fuzz_dir="${build}/fuzz"
corpus="${fuzz_dir}/corpus"
artifacts="${fuzz_dir}/artifacts"
mkdir -p "${corpus}" "${artifacts}"
cp "${root}"/scenarios/*.yaml "${corpus}/"
# One seed that also drives the override path ("#--option=value" lines, see the fuzzer).
{
  printf '#--horizon=7\n#--clearance=0.5\n#--formulation=avoid\n#--warm-start=shift\n'
  cat "${root}/scenarios/paper_box.yaml"
} >"${corpus}/overrides_seed.yaml"

echo "fuzzing load_scenario_fuzzer for ${seconds} s (corpus ${corpus})"
# -timeout: one input taking 10 s is a hang; -rss_limit_mb: memory blow-up is a bug too.
exec "${build}/tests/fuzz/load_scenario_fuzzer" \
  -max_total_time="${seconds}" \
  -timeout=10 \
  -rss_limit_mb=2048 \
  -max_len=16384 \
  -print_final_stats=1 \
  -dict="${root}/tests/fuzz/scenario.dict" \
  -artifact_prefix="${artifacts}/" \
  "${corpus}"
