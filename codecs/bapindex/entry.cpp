// Registration of BAP-Indexing in the codec registry (codecs/registry.cpp).
#include <cstring>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/decode_traffic.h"
#include "codecs/bapindex/study_rows.h"
#include "base/checksum.h"
#include "codecs/codec.h"

namespace bap {

namespace {

class BapIndexCodec final : public Codec {
 public:
  explicit BapIndexCodec(bapindex::Params p) : p_(p) {}
  std::string name() const override { return bapindex::kName; }
  std::string describe() const override { return p_.describe(); }
  Encoded encode(const Motion& m) const override { return bapindex::encode(m, p_); }
  StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const override {
    return bapindex::stream_info(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    bapindex::decode(bytes, out, file, p_.decode);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return bapindex::decode_working_bytes(bytes);
  }
  std::unique_ptr<PoseSampler> sampler(std::span<const std::byte> bytes, const std::string& file) const override {
    return bapindex::open_sampler(bytes, file, p_.decode);
  }
  std::string sample_cost() const override {
    return "O(t) in segments: from the first row, the segments up to t's, whole (with the default nd = n − 1, "
           "one segment: the whole stream)";
  }

 private:
  bapindex::Params p_;
};

}  // namespace

CodecEntry bapindex_codec_entry() {
  CodecEntry e{bapindex::kName, "BAP-Indexing: equal-frequency buckets, level-weighted tables (FDF, b, nd)", ".bai",
               bapindex::kMagic, bapindex::option_specs(), [](const OptionValues& o) -> std::unique_ptr<Codec> {
                 return std::make_unique<BapIndexCodec>(bapindex::params_from(o));
               }};
  // Open and closed loop × b 3..8 × byte and packed × FDF {0, 6, 12}; reduced: closed loop, b {4, 6, 8},
  // packed, FDF 0.
  e.frontier_sweep = {{"closed-loop", {"", "1"}, {"1"}},
                      {"bits", {"3", "4", "5", "6", "7", "8"}, {"4", "6", "8"}},
                      {"pack", {"", "1"}, {"1"}},
                      {"fdf", {"0", "6", "12"}, {"0"}}};
  e.decoder_choice.paths = bapindex::decoder_path_names();
  e.decoder_choice.resolve = [](const std::string& requested) -> std::string {
    return bapindex::decoder_path_name(bapindex::resolve_decoder_path(bapindex::parse_decoder_path(requested)));
  };
  e.count_traffic = [](std::span<const std::byte> bytes, MotionMatrix&, const std::string& file) {
    return bapindex::count_decode_traffic(bytes, file);
  };
  e.study_rows = bapindex::study_rows();
  e.trailer_checksum = [](std::span<const std::byte> body) {  // version 1: XXH32; 2 and later: XXH3's low 32 bits
    std::uint16_t version = 0;
    if (body.size() >= 6) std::memcpy(&version, body.data() + 4, 2);
    return version >= 2 ? checksum_xxh3_32(body) : checksum32(body);
  };
  // Every table mode, layout and flag at small b (the table is 4·2^b bytes).
  e.seed_options = {{},
                    {{"bits", "1"}},
                    {{"bits", "4"}, {"fdf", "6"}, {"nd", "3"}},
                    {{"bits", "3"}, {"pack", "1"}, {"nd", "2"}},
                    {{"bits", "10"}, {"fdf", "62"}},
                    {{"bits", "9"}, {"pack", "1"}, {"lut", "weighted"}, {"alpha", "2"}},
                    {{"bits", "5"}, {"lut", "mean"}, {"closed-loop", "1"}, {"unwrap", "1"}},
                    {{"bits", "12"}, {"nd", "4"}}};
  return e;
}

}  // namespace bap
