#!/usr/bin/env bash
# Runs one libFuzzer harness for a bounded time over a temporary copy of its seed corpus
# (the committed corpus is never written). Exit status: the fuzzer's (non-zero on a crash,
# hang, leak, out-of-memory or sanitizer report). Crash inputs are kept in <artifact_dir>.
# Usage: run_harness.sh <binary> <corpus_dir> <seconds> <timeout_s> <rss_limit_mb> <artifact_dir>
set -euo pipefail
bin=$1 corpus=$2 seconds=$3 timeout=$4 rss=$5 artifacts=$6
work=$(mktemp -d "${TMPDIR:-/tmp}/stwp_fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$artifacts"
cp "$corpus"/* "$work/corpus/"
echo "$(basename "$bin"): $(ls "$work/corpus" | wc -l) seed inputs, ${seconds} s"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
"$bin" -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb="$rss" \
  -print_final_stats=1 -artifact_prefix="$artifacts/" "$work/corpus"
