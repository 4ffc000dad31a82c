// bounded-rans's entropy decoder against htscodecs' rANS 4x16 on the same symbols: the zigzagged
// residuals bounded-rans codes (at its default 0.5 cm), one byte each (values ≥ 255 clamped, a
// handful), decoded by rans_uncompress_4x16 at order 0 and order 1: the 4-way scalar coder, and the
// 32-way layout (RANS_ORDER_X32) with htscodecs' own SIMD dispatch (AVX2/AVX-512 where present). BM_BoundedRans_Decode is the whole bounded-rans decode (rANS + prediction +
// floats), so the comparison is generous to htscodecs. Counters: ns per symbol, compressed bytes.
#include <benchmark/benchmark.h>
#include <htscodecs/rANS_static4x16.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "codecs/bounded/bounded.h"
#include "codecs/motion/io.h"

namespace {

struct Case {
  std::string name;
  bap::Motion motion;
  std::vector<std::byte> stream;
  std::vector<unsigned char> symbols;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = [] {
    std::vector<Case> out;
    const std::filesystem::path data = std::filesystem::path(BAPBENCH_SOURCE_DIR) / "data";
    for (const char* clip : {"02_01", "05_02"}) {
      Case k;
      k.name = clip;
      k.motion = bap::read_motion(data / (std::string(clip) + ".amc"));
      bap::bounded::EncodeReport rep;
      rep.keep_residuals = true;
      k.stream = bap::bounded::encode(k.motion, {}, &rep).bytes;
      for (std::uint32_t z : rep.residuals) k.symbols.push_back(static_cast<unsigned char>(z < 255 ? z : 255));
      out.push_back(std::move(k));
    }
    return out;
  }();
  return c;
}

void per_symbol(benchmark::State& state, std::size_t symbols, std::size_t bytes) {
  state.counters["ns_per_symbol"] = benchmark::Counter(static_cast<double>(symbols) * 1e-9,
                                                       benchmark::Counter::kIsIterationInvariantRate |
                                                           benchmark::Counter::kInvert);
  state.counters["compressed_bytes"] = static_cast<double>(bytes);
  state.counters["symbols"] = static_cast<double>(symbols);
}

void BM_BoundedRans_Decode(benchmark::State& state, const Case* k, bap::bounded::DecodePath path) {
  if (!bap::bounded::decode_path_supported(path)) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  bap::MotionMatrix out(k->motion.frames(), k->motion.dofs());
  for (auto _ : state) {
    bap::bounded::decode(k->stream, out, k->name, path);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  per_symbol(state, k->symbols.size(), k->stream.size());
}

void BM_HtsRans4x16_Decode(benchmark::State& state, const Case* k, int order, int cpu) {
  rans_set_cpu(cpu);
  unsigned int csize = 0;
  auto* in = const_cast<unsigned char*>(k->symbols.data());
  unsigned char* comp = rans_compress_4x16(in, static_cast<unsigned int>(k->symbols.size()), &csize, order);
  if (!comp) {
    state.SkipWithError("rans_compress_4x16 failed");
    return;
  }
  for (auto _ : state) {
    unsigned int usize = 0;
    unsigned char* back = rans_uncompress_4x16(comp, csize, &usize);
    benchmark::DoNotOptimize(back);
    std::free(back);
  }
  per_symbol(state, k->symbols.size(), csize);
  std::free(comp);
  rans_set_cpu(-1);
}

const bool registered = [] {
  for (const auto& k : cases()) {
    using bap::bounded::DecodePath;
    for (DecodePath p : {DecodePath::automatic, DecodePath::scalar, DecodePath::avx2, DecodePath::avx512, DecodePath::neon})
      benchmark::RegisterBenchmark(
          (std::string("BM_BoundedRans_Decode/") + bap::bounded::decode_path_name(p) + "/" + k.name).c_str(),
          BM_BoundedRans_Decode, &k, p);
    for (int order : {0, 1}) {
      benchmark::RegisterBenchmark(("BM_HtsRans4x16_Decode/o" + std::to_string(order) + "/scalar/" + k.name).c_str(),
                                   BM_HtsRans4x16_Decode, &k, order, 0);
      benchmark::RegisterBenchmark(("BM_HtsRans4x16_Decode/o" + std::to_string(order) + "/simd/" + k.name).c_str(),
                                   BM_HtsRans4x16_Decode, &k, order | RANS_ORDER_X32, -1);
    }
  }
  return true;
}();

}  // namespace
