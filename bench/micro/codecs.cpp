// BM_Encode / BM_Decode / BM_Sample for every registered codec on every default clip, with a memcpy baseline of
// the decoded size beside them (as lzbench does). Our meters ride along as user counters, only
// where they measure something: perf cycles/instructions, TSC reference cycles, RAPL joules.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "base/error.h"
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

// One pose at a time (Codec::sampler), over a fixed pseudo-random sequence of frame indices. Each pose
// is timed alone by the TSC (lfence/rdtscp pair, its own overhead included); ns_per_pose_median is the
// median over every pose of every iteration, and the wall time is the whole sequence.
void BM_Sample(benchmark::State& state, std::string codec_name, const Clip* clip) {
  auto codec = bap::find_codec(codec_name).create({});
  const auto enc = codec->encode(clip->motion);
  auto sampler = codec->sampler(enc.bytes, codec_name);
  constexpr int kPoses = 64;
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<Eigen::Index> pick(0, clip->motion.frames() - 1);
  std::vector<Eigen::Index> ts(kPoses);
  for (auto& t : ts) t = pick(rng);
  std::vector<float> pose(static_cast<std::size_t>(clip->motion.dofs()));
  std::vector<double> ticks;
  const bool tsc = bap::tsc_supported() && bap::tsc_calibration().available;
  for (auto _ : state) {
    for (Eigen::Index t : ts) {
      const std::uint64_t t0 = tsc ? bap::read_tsc_start() : 0;
      sampler->sample(t, pose);
      if (tsc) ticks.push_back(static_cast<double>(bap::read_tsc_end() - t0));
      benchmark::DoNotOptimize(pose.data());
      benchmark::ClobberMemory();
    }
  }
  if (!ticks.empty()) {
    std::nth_element(ticks.begin(), ticks.begin() + static_cast<std::ptrdiff_t>(ticks.size() / 2), ticks.end());
    state.counters["ns_per_pose_median"] = ticks[ticks.size() / 2] / bap::tsc_calibration().hz * 1e9;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kPoses);
  state.counters["poses"] = kPoses;
  state.counters["frames"] = static_cast<double>(clip->motion.frames());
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
      benchmark::RegisterBenchmark(("BM_Sample/" + entry.name + "/" + clip.name).c_str(), BM_Sample, entry.name, &clip)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("BM_Encode/" + entry.name + "/" + clip.name).c_str(), BM_Encode, entry.name, &clip)
          ->Unit(benchmark::kMicrosecond);
    }
    // Each decoder loop this CPU runs, of every codec that has a choice, and without the checksum
    // where the codec can skip it (BM_Decode/<codec> above is decoder=auto).
    for (const auto& entry : bap::codec_registry()) {
      if (!entry.decoder_choice) continue;
      const bool verify_option = entry.option("verify") != nullptr;
      for (const std::string& path : entry.decoder_choice.paths) {
        try {
          (void)entry.decoder_choice.resolve(path);
        } catch (const bap::UsageError&) {
          continue;  // this CPU lacks it
        }
        for (const char* verify : {"1", "0"}) {
          if (!verify_option && verify[0] == '0') continue;
          bap::CodecOptions o{{"decoder", path}};
          std::string label = "decoder=" + path;
          if (verify_option) o["verify"] = verify, label += std::string(",verify=") + verify;
          benchmark::RegisterBenchmark(("BM_Decode/" + entry.name + ":" + label + "/" + clip.name).c_str(), BM_Decode,
                                       entry.name, &clip, o);
        }
      }
    }
  }
  return true;
}();

}  // namespace
