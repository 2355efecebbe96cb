#!/usr/bin/env bash
# Installs what is missing, builds stwp and runs the whole test suite: the Release build, the
# ROS 1 bridge added to it (its own install step brings Debian's ROS 1 core), an
# AddressSanitizer + UndefinedBehaviorSanitizer build, and the fuzz harnesses (clang).
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${STWP_JOBS:-$(nproc)}
start=$SECONDS
# Prints a section header with the time spent so far, so a slow CI run shows where it went.
section() { echo "== [$(( (SECONDS - start) / 60 ))m$(( (SECONDS - start) % 60 ))s] $*"; }
section "Installing what is missing"
./install.sh

section "Release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 900

section "ROS 1 bridge (installs Debian's ROS 1 core; the library and the main experiment need none)"
STWP_ROS_BUILD_DIR=build ./tests/ros/run.sh

section "Sanitizer (ASan + UBSan) build and tests"
# -O1 keeps the instrumented build quick to compile and still fast enough to run.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DSTWP_SANITIZE=ON \
  -DSTWP_BUILD_BENCHMARKS=OFF -DSTWP_BUILD_EXPERIMENTS=OFF > /dev/null
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 1800

section "Fuzzing (libFuzzer, clang, ASan + UBSan): every input reader for 60 s"
./tests/fuzz/run.sh
section "All passed"
