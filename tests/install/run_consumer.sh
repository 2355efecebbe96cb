#!/usr/bin/env bash
# usage: run_consumer.sh <stwp build dir> <consumer source dir> <work dir>
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
# The consumer runs from the prefix it is installed into, so the library must find the
# installed share/stwp (docs/local.md#where-the-default-weights-are-found).
cmake --install "$work/build" --prefix "$work/prefix" >> "$work/install.log"
env -u STWP_DATA_DIR "$work/prefix/bin/stwp_consumer" "$work/prefix"
