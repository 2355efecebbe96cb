// The one main() of stwp-bench-sim; the other files in this folder only register benchmarks.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
