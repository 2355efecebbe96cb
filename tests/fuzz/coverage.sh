#!/usr/bin/env bash
# Line coverage of the input readers under their fuzz harnesses (docs/reliability.md):
# builds build-fuzz-cov (the fuzz build plus -fprofile-instr-generate -fcoverage-mapping),
# replays each harness's seed corpus, then fuzzes it for SECONDS (default 60) and replays the
# grown corpus, and prints llvm-cov's line coverage of the reader sources for both stages.
# Usage: tests/fuzz/coverage.sh [SECONDS]. Writes only under build-fuzz-cov/.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
jobs=${STWP_JOBS:-$(nproc)}
src=$PWD
out=$src/build-fuzz-cov/coverage
cmake -S . -B build-fuzz-cov -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g" -DSTWP_BUILD_FUZZERS=ON -DSTWP_FUZZ_COVERAGE=ON \
  -DSTWP_BUILD_TESTS=OFF -DSTWP_BUILD_BENCHMARKS=OFF -DSTWP_BUILD_EXPERIMENTS=OFF > /dev/null
cmake --build build-fuzz-cov -j"$jobs" --target stwp_fuzzers
rm -rf "$out" && mkdir -p "$out"
export TMPDIR=$out ASAN_OPTIONS=detect_leaks=0
readers="core/src/map_io.cpp core/src/image.cpp sim/src/scenario.cpp backend/src/problem_io.cpp"
harnesses="ros_map movingai scenario refine_problem"
objects=(build-fuzz-cov/bin/fuzz_ros_map)
for h in $harnesses; do
  bin=build-fuzz-cov/bin/fuzz_$h
  [ "$h" = ros_map ] || objects+=(-object "$bin")
  mkdir -p "$out/$h/corpus"
  cp tests/fuzz/corpus/$h/* "$out/$h/corpus/"
  LLVM_PROFILE_FILE="$out/$h/seeds.profraw" "$bin" -runs=0 "$out/$h/corpus" > "$out/$h/seeds.log" 2>&1
  LLVM_PROFILE_FILE=/dev/null "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$out/$h/" "$out/$h/corpus" > "$out/$h/fuzz.log" 2>&1
  LLVM_PROFILE_FILE="$out/$h/fuzzed.profraw" "$bin" -runs=0 "$out/$h/corpus" > "$out/$h/fuzzed.log" 2>&1
  echo "$h: seeds $(ls tests/fuzz/corpus/$h | wc -l) inputs; after ${seconds} s" \
       "$(ls "$out/$h/corpus" | wc -l) inputs, $(cat "$out/$h/corpus"/* | wc -c) bytes"
done
# One profile per stage over all harnesses: a file read by two harnesses (map_io.cpp) counts
# the lines either ran. The files also hold writers and non-reader code (the scenario clock,
# PNG writing); coverage_by_reader.awk sums the per-function counts of each reader alone.
for stage in seeds fuzzed; do
  llvm-profdata merge -sparse "$out"/*/"$stage".profraw -o "$out/$stage.profdata"
  echo "== line coverage, $stage corpora: whole files"
  # shellcheck disable=SC2086
  llvm-cov report "${objects[@]}" -instr-profile="$out/$stage.profdata" $readers 2> /dev/null
  # shellcheck disable=SC2086
  llvm-cov report -show-functions "${objects[@]}" -instr-profile="$out/$stage.profdata" \
    $readers 2> /dev/null | c++filt > "$out/$stage.functions.txt"
  echo "== line coverage, $stage corpora: reader functions"
  awk -f tests/fuzz/coverage_by_reader.awk "$out/$stage.functions.txt"
done
echo "per-function tables: $out/{seeds,fuzzed}.functions.txt"
