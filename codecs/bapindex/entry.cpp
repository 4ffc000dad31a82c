// Registration of BAP-Indexing in the codec registry (codecs/registry.cpp).
#include "codecs/bapindex/bapindex.h"
#include "codecs/codec.h"

namespace bap {

namespace {

class BapIndexCodec final : public Codec {
 public:
  explicit BapIndexCodec(bapindex::Params p) : p_(p) {}
  std::string name() const override { return "bapindex"; }
  std::string describe() const override { return p_.describe(); }
  Encoded encode(const Motion& m) const override { return bapindex::encode(m, p_); }
  StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) const override {
    return bapindex::probe(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    bapindex::decode(bytes, out, file, p_.decode);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return bapindex::decode_working_bytes(bytes);
  }

 private:
  bapindex::Params p_;
};

// Open and closed loop × b 3..8 × byte and packed × FDF {0, 6, 12}; reduced: closed loop, b {4, 6, 8},
// packed, FDF 0.
std::vector<CodecOptions> frontier_grid(bool reduced) {
  std::vector<CodecOptions> g;
  for (bool closed : {false, true})
    for (int b = 3; b <= 8; ++b)
      for (bool pack : {false, true})
        for (int fdf : {0, 6, 12}) {
          if (reduced && (!closed || b % 2 || !pack || fdf != 0 || b < 4)) continue;
          static const char* const digits[] = {"0", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12"};
          CodecOptions o;
          o.emplace("bits", digits[b]);
          o.emplace("fdf", digits[fdf]);
          if (closed) o.emplace("closed-loop", "1");
          if (pack) o.emplace("pack", "1");
          g.push_back(std::move(o));
        }
  return g;
}

}  // namespace

CodecEntry bapindex_codec_entry() {
  CodecEntry e{"bapindex", "BAP-Indexing: equal-frequency buckets, level-weighted tables (FDF, b, nd)", ".bai",
               bapindex::kMagic, [](const CodecOptions& opt) -> std::unique_ptr<Codec> {
                 return std::make_unique<BapIndexCodec>(bapindex::parse_options(opt));
               }};
  e.options = {
      {"fdf", "INT", "0", "leading columns kept as float32 (FDF), 0..m"},
      {"bits", "INT", "8", "index bits b, 1..16"},
      {"nd", "INT", "n-1", "rows of d per segment"},
      {"lut", "selective|mean|weighted", "selective", "table entry of a bucket (sec. 3.2, eq. 1)"},
      {"alpha", "FLOAT", "1", "eq. 1 weight exponent (lut weighted only)"},
      {"rqt", "FLOAT", "10000", "resolution term M: values scaled by M and rounded before bucketing"},
      {"closed-loop", "FLAG", "0", "index against the reconstructed previous row"},
      {"unwrap", "FLAG", "0", "unwrap Euler angles across ±180° before differencing"},
      {"pack", "FLAG", "0", "bit-packed b-bit indices"},
      {"fdf-order", "file|level", "file", "first FDF columns in ASF file order, or sorted by level (stored)"},
      {"decoder", "scalar|avx2|avx512|auto", "auto", "decoder loop (all bit-identical); auto: widest this CPU runs"},
      {"verify", "FLAG", "1", "check the trailer checksum on decode (0: time the loop alone)"},
  };
  e.frontier_grid = frontier_grid;
  return e;
}

}  // namespace bap
