#!/usr/bin/env bash
# Builds the libFuzzer targets of the readers with Clang (in build-fuzz/) and runs each for SECONDS
# (default 20) on its corpus in fuzz/corpus/NAME, under AddressSanitizer and UndefinedBehaviorSanitizer.
# New inputs go to a temporary folder (the corpus in the repository is only read); a crash, leak,
# hang or uncaught exception stops the script with the input saved as build-fuzz/artifacts/NAME-*.
# Usage: scripts/run-fuzzers.sh [SECONDS]   (needs clang, libclang-rt-14-dev, libomp-14-dev)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
targets=(experiment_reader sample_reader lammps_reader checkpoint_reader)

cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DSTAIRCASE_FUZZ=ON \
  -DSTAIRCASE_BUILD_CLI=OFF -DSTAIRCASE_BUILD_TESTS=OFF -DSTAIRCASE_BUILD_BENCH=OFF -DSTAIRCASE_MPI=OFF
cmake --build build-fuzz -j2 --target "${targets[@]/%/_fuzz}"

mkdir -p build-fuzz/artifacts
for name in "${targets[@]}"; do
  found="$(mktemp -d)"
  echo "== ${name}: ${seconds} s on fuzz/corpus/${name}"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/fuzz/${name}_fuzz" -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="build-fuzz/artifacts/${name}-" "${found}" "fuzz/corpus/${name}"
  rm -rf "${found}"
done
