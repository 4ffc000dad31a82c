// BM_Encode / BM_Decode for every registered codec on every default clip, with a memcpy baseline of
// the decoded size beside them (as lzbench does). Our meters ride along as user counters, only
// where they measure something: perf cycles/instructions, TSC reference cycles, RAPL joules.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "bench/runner/study.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "energy/clock.h"
#include "energy/counters.h"

namespace {
namespace fs = std::filesystem;

struct Clip {
  std::string name;
  bap::Motion motion;
};

const std::vector<Clip>& clips() {
  static const std::vector<Clip> c = [] {
    std::vector<Clip> out;
    for (const auto& spec : bap::bench::read_clip_manifest(fs::path(BAPBENCH_SOURCE_DIR) / "data")) {
      bap::ReadOptions ro;
      ro.fps = spec.source_fps;
      out.push_back({spec.motion + "/" + spec.clip, bap::read_amc(spec.file, bap::read_asf(spec.asf, ro), ro)});
    }
    return out;
  }();
  return c;
}

// One counter group for the process; events that do not open here are simply not reported.
bap::CounterGroup& counters() {
  static bap::CounterGroup g({"cycles", "instructions"});
  return g;
}

// Wraps each iteration in the counters and the TSC; adds per-frame user counters for what was measured.
class Metered {
 public:
  explicit Metered(benchmark::State& state) : state_(state) {}
  void start() {
    counters().start();
    tsc0_ = bap::tsc_supported() ? bap::read_tsc_start() : 0;
  }
  void stop() {
    if (bap::tsc_supported()) tsc_ += static_cast<double>(bap::read_tsc_end() - tsc0_);
    counters().stop();
    for (std::size_t e = 0; e < 2; ++e)
      if (auto v = counters().value(e)) sums_[e] += v->value, have_[e] = true;
  }
  void report(std::size_t frames, std::size_t bytes_per_iter) {
    const double per = static_cast<double>(state_.iterations()) * static_cast<double>(frames);
    using C = benchmark::Counter;
    if (have_[0]) state_.counters["cycles_per_frame"] = C(sums_[0] / per);
    if (have_[1]) state_.counters["instructions_per_frame"] = C(sums_[1] / per);
    if (bap::tsc_supported()) state_.counters["tsc_ref_cycles_per_frame"] = C(tsc_ / per);
    state_.counters["frames"] = static_cast<double>(frames);
    state_.SetBytesProcessed(static_cast<std::int64_t>(state_.iterations()) * static_cast<std::int64_t>(bytes_per_iter));
  }

 private:
  benchmark::State& state_;
  std::uint64_t tsc0_ = 0;
  double tsc_ = 0, sums_[2] = {0, 0};
  bool have_[2] = {false, false};
};

void BM_Encode(benchmark::State& state, std::string codec_name, const Clip* clip) {
  auto codec = bap::find_codec(codec_name).create({});
  Metered meter(state);
  for (auto _ : state) {
    meter.start();
    auto enc = codec->encode(clip->motion);
    meter.stop();
    benchmark::DoNotOptimize(enc.bytes.data());
  }
  meter.report(static_cast<std::size_t>(clip->motion.frames()), static_cast<std::size_t>(clip->motion.X.size()) * 4);
}

void BM_Decode(benchmark::State& state, std::string codec_name, const Clip* clip, bap::CodecOptions opt) {
  auto codec = bap::find_codec(codec_name).create(opt);
  const auto enc = codec->encode(clip->motion);
  bap::MotionMatrix out(clip->motion.frames(), clip->motion.dofs());
  Metered meter(state);
  for (auto _ : state) {
    meter.start();
    codec->decode(enc.bytes, out, codec_name);
    meter.stop();
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  meter.report(static_cast<std::size_t>(clip->motion.frames()), static_cast<std::size_t>(out.size()) * 4);
  state.counters["compressed_bytes"] = static_cast<double>(enc.bytes.size());
}

// The floor: copying the decoded floats.
void BM_Memcpy(benchmark::State& state, const Clip* clip) {
  const bap::MotionMatrix& src = clip->motion.X;
  bap::MotionMatrix dst(src.rows(), src.cols());
  const std::size_t bytes = static_cast<std::size_t>(src.size()) * sizeof(float);
  Metered meter(state);
  for (auto _ : state) {
    meter.start();
    std::memcpy(dst.data(), src.data(), bytes);
    meter.stop();
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  meter.report(static_cast<std::size_t>(src.rows()), bytes);
}

const bool registered = [] {
  for (const auto& clip : clips()) {
    benchmark::RegisterBenchmark(("BM_Memcpy/" + clip.name).c_str(), BM_Memcpy, &clip);
    for (const auto& entry : bap::codec_registry()) {
      benchmark::RegisterBenchmark(("BM_Decode/" + entry.name + "/" + clip.name).c_str(), BM_Decode, entry.name, &clip,
                                   bap::CodecOptions{});
      benchmark::RegisterBenchmark(("BM_Encode/" + entry.name + "/" + clip.name).c_str(), BM_Encode, entry.name, &clip)
          ->Unit(benchmark::kMicrosecond);
    }
    // BAP-Indexing per decoder loop this CPU runs, with and without the checksum
    // (BM_Decode/bapindex above is decoder=auto, verify=1).
    for (const char* path : {"scalar", "avx2", "avx512"}) {
      if (!bap::bapindex::decoder_path_supported(bap::bapindex::parse_decoder_path(path))) continue;
      for (const char* verify : {"1", "0"})
        benchmark::RegisterBenchmark(
            ("BM_Decode/bapindex:decoder=" + std::string(path) + ",verify=" + verify + "/" + clip.name).c_str(),
            BM_Decode, "bapindex", &clip, bap::CodecOptions{{"decoder", path}, {"verify", verify}});
    }
  }
  return true;
}();

}  // namespace
