#!/usr/bin/env bash
# Runs a stwp-experiment sweep as N local processes (--shard k/N, one process per shard, each
# with --jobs 1 unless the flags say otherwise) and merges the shards.
#   experiments/cluster/run_local_shards.sh N OUT [stwp-experiment flags...]
# Shard k writes OUT/shard-k/ (log in OUT/shard-k.log); the merged report lands in OUT/merged/.
# Run it again after an interruption: every shard resumes where it stopped.
# STWP_EXPERIMENT names the binary (default: build/bin/stwp-experiment of this checkout).
set -euo pipefail
if [[ $# -lt 2 ]] || ! [[ $1 =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 N OUT [stwp-experiment flags...]" >&2
  exit 2
fi
n=$1
out=$2
shift 2
bin=${STWP_EXPERIMENT:-$(cd "$(dirname "$0")/../.." && pwd)/build/bin/stwp-experiment}
if [[ ! -x $bin ]]; then
  echo "$0: no stwp-experiment at $bin (build it, or set STWP_EXPERIMENT)" >&2
  exit 2
fi
mkdir -p "$out"
pids=()
for k in $(seq 1 "$n"); do
  "$bin" --jobs 1 "$@" --shard "$k/$n" --out "$out/shard-$k" > "$out/shard-$k.log" 2>&1 &
  pids+=($!)
done
failed=0
for k in $(seq 1 "$n"); do
  if ! wait "${pids[$((k - 1))]}"; then
    echo "$0: shard $k/$n failed; see $out/shard-$k.log" >&2
    tail -n 5 "$out/shard-$k.log" >&2
    failed=1
  fi
done
[[ $failed -eq 0 ]] || exit 1
shards=()
for k in $(seq 1 "$n"); do shards+=("$out/shard-$k"); done
exec "$bin" merge "${shards[@]}" --out "$out/merged"
