// Coder-only benchmarks: the FBA adaptive arithmetic coder (linear search) against the range coder
// with Fenwick-tree models, on seeded Laplacian symbols shaped like quantized residuals: frames of
// 62 columns, one model per column, a flush per frame (FBA). Args: alphabet size, Laplace spread.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"

namespace {

constexpr int kColumns = 62;
constexpr int kFrames = 1000;

struct Workload {
  std::vector<int> alphabets;
  std::vector<int> symbols;  // kFrames × kColumns
};

Workload make_workload(int alphabet, double spread) {
  Workload w;
  w.alphabets.assign(kColumns, alphabet);
  std::mt19937 rng(2007);
  std::exponential_distribution<double> mag(1.0 / spread);
  w.symbols.resize(std::size_t{kFrames} * kColumns);
  for (int& s : w.symbols) {
    const double v = (rng() & 1 ? 1 : -1) * mag(rng);
    s = std::clamp(alphabet / 2 + static_cast<int>(v), 0, alphabet - 1);
  }
  return w;
}

std::vector<std::byte> fba_encode(const Workload& w) {
  bap::fba::ModelSet models(w.alphabets);
  bap::fba::Encoder enc;
  for (int t = 0; t < kFrames; ++t) {
    for (int c = 0; c < kColumns; ++c) enc.encode(models[c], w.symbols[std::size_t(t) * kColumns + c]);
    enc.end_frame();
  }
  return enc.finish();
}

std::vector<std::byte> rc_encode(const Workload& w) {
  bap::rc::ModelSet models(w.alphabets);
  bap::rc::Encoder enc;
  for (int t = 0; t < kFrames; ++t)
    for (int c = 0; c < kColumns; ++c) enc.encode(models[c], w.symbols[std::size_t(t) * kColumns + c]);
  return enc.finish();
}

void set_counters(benchmark::State& state, std::size_t bytes) {
  state.SetItemsProcessed(state.iterations() * kFrames * kColumns);
  state.counters["coded_bytes"] = static_cast<double>(bytes);
  state.counters["bits_per_symbol"] = 8.0 * static_cast<double>(bytes) / (kFrames * kColumns);
}

void BM_FbaEncode(benchmark::State& state) {
  const Workload w = make_workload(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto out = fba_encode(w);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, bytes);
}

void BM_FbaDecode(benchmark::State& state) {
  const Workload w = make_workload(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const auto bytes = fba_encode(w);
  const std::string file = "bench";
  bap::fba::ModelSet models(w.alphabets);
  for (auto _ : state) {
    models.reset_all();
    bap::fba::Decoder dec(bytes, file, 0);
    long sum = 0;
    for (int t = 0; t < kFrames; ++t) {
      dec.begin_frame();
      for (int c = 0; c < kColumns; ++c) sum += dec.decode(models[c]);
      dec.end_frame();
    }
    benchmark::DoNotOptimize(sum);
  }
  set_counters(state, bytes.size());
}

void BM_RangeEncode(benchmark::State& state) {
  const Workload w = make_workload(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto out = rc_encode(w);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  set_counters(state, bytes);
}

void BM_RangeDecode(benchmark::State& state) {
  const Workload w = make_workload(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const auto bytes = rc_encode(w);
  const std::string file = "bench";
  bap::rc::ModelSet models(w.alphabets);
  for (auto _ : state) {
    models.reset_all();
    bap::rc::Decoder dec(bytes, file, 0);
    long sum = 0;
    for (int i = 0; i < kFrames * kColumns; ++i) sum += dec.decode(models[static_cast<std::size_t>(i % kColumns)]);
    benchmark::DoNotOptimize(sum);
  }
  set_counters(state, bytes.size());
}

// {alphabet, spread}: a narrow residual column, a typical step-16 column, a wide one.
#define CODER_ARGS Args({32, 3})->Args({512, 40})->Args({4000, 300})->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_FbaEncode)->CODER_ARGS;
BENCHMARK(BM_FbaDecode)->CODER_ARGS;
BENCHMARK(BM_RangeEncode)->CODER_ARGS;
BENCHMARK(BM_RangeDecode)->CODER_ARGS;

}  // namespace
