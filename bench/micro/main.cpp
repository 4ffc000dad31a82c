// The one main() of bapbench_micro; every bench/micro/*.cpp registers its cases with BENCHMARK().
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
