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

}  // namespace

CodecEntry bapindex_codec_entry() {
  return {"bapindex", "BAP-Indexing: equal-frequency buckets, level-weighted tables (FDF, b, nd)", ".bai",
          bapindex::kMagic, [](const CodecOptions& opt) -> std::unique_ptr<Codec> {
            return std::make_unique<BapIndexCodec>(bapindex::parse_options(opt));
          }};
}

}  // namespace bap
