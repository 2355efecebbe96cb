#!/usr/bin/env bash
# Installs what is missing, builds stwp and runs the whole test suite: the Release build, the
# ROS 1 bridge added to it (its own install step brings Debian's ROS 1 core), and one clang
# AddressSanitizer + UndefinedBehaviorSanitizer build that runs the sanitized soak and the fuzz
# harnesses of the input readers (tests/fuzz/run.sh does the latter alone; tests/sanitize.sh
# runs the whole suite under the sanitizers).
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${STWP_JOBS:-$(nproc)}
# A new build tree uses Ninja (it keeps every core busy across targets); an existing tree
# keeps the generator it was made with.
export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
start=$SECONDS
# Under CI every warning of stwp's own code is an error (GCC and clang builds alike).
werror=OFF
if [ "${CI:-}" = true ]; then werror=ON; fi
# Prints a section header with the time spent so far, so a slow CI run shows where it went.
# `times`' second line is the CPU time (user, sys) of everything this script ran so far; it
# must run in this shell (not in a pipe or $(...)) to see this shell's children.
times_file=$(mktemp)
trap 'rm -f "$times_file"' EXIT
section() {
  times > "$times_file"
  echo "== [$(( (SECONDS - start) / 60 ))m$(( (SECONDS - start) % 60 ))s, CPU $(tail -1 "$times_file")] $*"
}
section "Installing what is missing"
./install.sh

section "Release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSTWP_WERROR=$werror > /dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 900

section "ROS 1 bridge (installs Debian's ROS 1 core; the library and the main experiment need none)"
STWP_ROS_BUILD_DIR=build ./tests/ros/run.sh

section "Sanitizer build (clang, ASan + UBSan): the soak and the fuzz harnesses in one tree"
# One instrumented tree: every target ASan + UBSan, the readers and the harnesses also
# libFuzzer's coverage instrumentation. It builds what it runs: stwp-soak (seeded random
# episodes of every arm with CADRL and ORCA, through the whole pipeline) and the harnesses.
# -O1 without NDEBUG keeps it quick to compile, fast enough to run, and Eigen's own checks on.
# The whole test suite under the sanitizers is tests/sanitize.sh (docs/reliability.md).
cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DSTWP_BUILD_FUZZERS=ON -DSTWP_BUILD_BENCHMARKS=OFF \
  -DSTWP_WERROR=$werror > /dev/null
cmake --build build-asan -j"$jobs" --target stwp-soak stwp_fuzzers
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -L soak --output-on-failure -j"$jobs" --timeout 1800

section "Fuzzing (libFuzzer): every input reader for 60 s"
ctest --test-dir build-asan -L fuzz --output-on-failure -j"$jobs"
section "All passed"
