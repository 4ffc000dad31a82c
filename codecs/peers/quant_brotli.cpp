// quant-brotli: the closed-loop quantised differences (quantized.h), compressed by brotli at
// quality 11 with the window sized to the input. In draco's place (FORMAT.md says why).
#include <brotli/decode.h>
#include <brotli/encode.h>
#include <fmt/format.h>

#include <algorithm>
#include <bit>

#include "base/error.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"

namespace bap::peers {
namespace {

int window_bits_for(std::size_t bytes) {
  const int need = bytes <= 1 ? 1 : static_cast<int>(std::bit_width(bytes - 1));
  return std::clamp(need, BROTLI_MIN_WINDOW_BITS, BROTLI_MAX_WINDOW_BITS);
}

class QuantBrotli final : public QuantCodec {
 public:
  QuantBrotli(int step, int quality) : QuantCodec("quant-brotli", kMagicQuantBrotli, step), quality_(quality) {}
  std::string describe() const override {
    const std::uint32_t v = BrotliEncoderVersion();
    return fmt::format("step={} unit=1e-5rad brotli quality={} (libbrotli {}.{}.{})", step(), quality_, v >> 24,
                       (v >> 12) & 0xfff, v & 0xfff);
  }

 protected:
  std::uint8_t variant() const override { return static_cast<std::uint8_t>(quality_); }
  std::vector<std::byte> compress(std::span<const std::byte> raw, int) const override {
    std::vector<std::byte> out(BrotliEncoderMaxCompressedSize(raw.size()) + 16);
    std::size_t size = out.size();
    if (!BrotliEncoderCompress(quality_, window_bits_for(raw.size()), BROTLI_MODE_GENERIC, raw.size(),
                               reinterpret_cast<const std::uint8_t*>(raw.data()), &size,
                               reinterpret_cast<std::uint8_t*>(out.data())))
      throw std::runtime_error("quant-brotli: BrotliEncoderCompress failed");
    out.resize(size);
    return out;
  }
  void decompress(const Header& h, std::span<const std::byte> payload, std::span<std::byte> raw_out,
                  const std::string& file) const override {
    std::size_t size = raw_out.size();  // the decoder never writes past it
    const BrotliDecoderResult r =
        BrotliDecoderDecompress(payload.size(), reinterpret_cast<const std::uint8_t*>(payload.data()), &size,
                                reinterpret_cast<std::uint8_t*>(raw_out.data()));
    if (r != BROTLI_DECODER_RESULT_SUCCESS || size != raw_out.size())
      throw InputError::at_byte(file, h.payload_offset,
                                fmt::format("brotli payload does not decode to {} bytes", raw_out.size()));
  }
  // Brotli can repeat a short match for megabytes: only kMaxCells bounds the output.
  std::uint64_t max_raw_per_payload_byte() const override { return 0; }

 private:
  int quality_;
};

}  // namespace

CodecEntry quant_brotli_codec_entry() {
  CodecEntry e;
  e.name = "quant-brotli";
  e.summary = "peer: mpeg4's closed-loop quantised differences, column-major int16/int32, brotli quality 11";
  e.extension = ".qbr";
  e.magic = kMagicQuantBrotli;
  e.build = [](const OptionValues& o) -> std::unique_ptr<Codec> {
    return std::make_unique<QuantBrotli>(o.integer("step"), o.integer("quality"));
  };
  e.options = {step_option(), int_option("quality", std::to_string(BROTLI_MAX_QUALITY), BROTLI_MIN_QUALITY,
                                         BROTLI_MAX_QUALITY, "brotli quality")};
  e.frontier_sweep = {step_sweep()};
  e.peer = true;
  const std::uint32_t v = BrotliEncoderVersion();  // major << 24 | minor << 12 | patch
  e.libraries = {{"brotli", fmt::format("{}.{}.{} (runtime)", v >> 24, (v >> 12) & 0xfff, v & 0xfff)}};
  e.seed_options = {{}, {{"step", "1"}}, {{"step", "4096"}}};
  return e;
}

}  // namespace bap::peers
