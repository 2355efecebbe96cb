#!/usr/bin/env bash
# Installs what is missing, builds stwp and runs the main experiment on the built-in office map
# and scenarios. Extra arguments are passed to stwp-experiment (see docs/experiments.md).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${STWP_JOBS:-$(nproc)}
# A new build tree uses Ninja (it keeps every core busy across targets); an existing tree
# keeps the generator it was made with.
export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
./install.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs"
exec build/bin/stwp-experiment --out out/main --jobs "$jobs" "$@"
