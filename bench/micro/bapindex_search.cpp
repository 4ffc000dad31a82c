// The full QCP grid of sec. 4.3 on the jog clip 02_03: FDF 0..62 × nd 30..n, b = 8, both cores.
// Its CPU column is the process's (every thread's) CPU time: on a loaded machine, CPU time / threads
// is the nearer estimate of the idle wall time.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <filesystem>

#include "codecs/bapindex/qcp_search.h"
#include "codecs/motion/io.h"

namespace {

void BM_QcpSearch(benchmark::State& state) {
  const std::filesystem::path data = std::filesystem::path(BAPBENCH_SOURCE_DIR) / "data";
  const bap::Motion jog = bap::read_motion(data / "02_03.amc", data / "02.asf");
  bap::bapindex::SearchOptions opt;  // f = 0.35, γ = δ = 1, b = {8}, nd 30..n, FDF 0..m
  std::size_t points = 0;
  for (auto _ : state) {
    auto r = bap::bapindex::qcp_search(jog, opt);
    points = r.grid.size();
    benchmark::DoNotOptimize(r.best.def);
  }
  state.counters["grid_points"] = static_cast<double>(points);
  state.counters["frames"] = static_cast<double>(jog.frames());
  state.counters["threads"] = omp_get_max_threads();
}
BENCHMARK(BM_QcpSearch)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(2.0);

}  // namespace
