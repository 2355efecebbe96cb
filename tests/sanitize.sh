#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang, -O1 -g1,
# Eigen's own checks on, the experiment binaries included) in build-sanitize. About 25 minutes
# cold on 2 cores; tests/run_all.sh runs the sanitized soak and the fuzz harnesses instead
# (docs/reliability.md, "What runs where"). Exits non-zero on any failure or sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${STWP_JOBS:-$(nproc)}
# A new build tree uses Ninja (it keeps every core busy across targets); an existing tree
# keeps the generator it was made with.
export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
./install.sh
cmake -S . -B build-sanitize -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DSTWP_SANITIZE=ON -DSTWP_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build build-sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" --timeout 1800 "$@"
