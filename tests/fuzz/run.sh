#!/usr/bin/env bash
# Builds the libFuzzer harnesses of the input readers with clang (ASan + UBSan) in build-fuzz
# and runs every one for STWP_FUZZ_SECONDS (default 60) over a temporary copy of its seed
# corpus: `ctest -L fuzz`. Exits non-zero on any crash, hang, leak or sanitizer report; the
# offending input is left in build-fuzz/tests/fuzz/artifacts/<harness>/.
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=${STWP_JOBS:-$(nproc)}
./install.sh

echo "== Fuzz build (clang, libFuzzer + ASan + UBSan)"
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 with assertions on (no NDEBUG): Eigen's and the library's own checks stay active.
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g" "${launcher[@]}" \
  -DSTWP_BUILD_FUZZERS=ON -DSTWP_BUILD_TESTS=OFF -DSTWP_BUILD_BENCHMARKS=OFF \
  -DSTWP_BUILD_EXPERIMENTS=OFF -DSTWP_FUZZ_SECONDS="${STWP_FUZZ_SECONDS:-60}" > /dev/null
cmake --build build-fuzz -j"$jobs" --target stwp_fuzzers

echo "== Fuzzing the input readers (${STWP_FUZZ_SECONDS:-60} s each)"
ctest --test-dir build-fuzz -L fuzz --output-on-failure -j"$jobs"
