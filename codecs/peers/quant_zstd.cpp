// quant-zstd: the closed-loop quantised differences (quantized.h), compressed by zstd at level 22 (--ultra).
#include <fmt/format.h>
#include <zstd.h>

#include "base/error.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"

namespace bap::peers {
namespace {

// A raw (RLE) block turns 4 bytes into up to 128 KiB: the most one zstd payload byte can give.
constexpr std::uint64_t kZstdMaxRatio = 1u << 15;

class QuantZstd final : public QuantCodec {
 public:
  QuantZstd(int step, int level) : QuantCodec("quant-zstd", kMagicQuantZstd, step), level_(level) {}
  std::string describe() const override {
    return fmt::format("step={} unit=1e-5rad zstd level={} (libzstd {})", step(), level_, ZSTD_versionString());
  }

 protected:
  std::vector<std::byte> compress(std::span<const std::byte> raw, int) const override {
    std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level_);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  void decompress(const Header& h, std::span<const std::byte> payload, std::span<std::byte> raw_out,
                  const std::string& file) const override {
    const std::size_t at = h.payload_offset;
    const unsigned long long declared = ZSTD_getFrameContentSize(payload.data(), payload.size());
    if (declared != h.raw_bytes)
      throw InputError::at_byte(file, at, fmt::format("zstd frame declares {} bytes, the header {}",
                                                      declared >= ZSTD_CONTENTSIZE_ERROR ? 0 : declared, h.raw_bytes));
    thread_local std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
    const std::size_t n = ZSTD_decompressDCtx(dctx.get(), raw_out.data(), raw_out.size(), payload.data(), payload.size());
    if (ZSTD_isError(n) || n != raw_out.size())
      throw InputError::at_byte(file, at, fmt::format("zstd payload does not decode: {}",
                                                      ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short output"));
  }
  std::uint64_t max_raw_per_payload_byte() const override { return kZstdMaxRatio; }

 private:
  int level_;
};

}  // namespace

CodecEntry quant_zstd_codec_entry() {
  CodecEntry e;
  e.name = "quant-zstd";
  e.summary = "peer: mpeg4's closed-loop quantised differences, column-major int16/int32, zstd level 22";
  e.extension = ".qzs";
  e.magic = kMagicQuantZstd;
  e.build = [](const OptionValues& o) -> std::unique_ptr<Codec> {
    return std::make_unique<QuantZstd>(o.integer("step"), o.integer("level"));
  };
  e.options = {step_option(), int_option("level", std::to_string(ZSTD_maxCLevel()), 1, ZSTD_maxCLevel(),
                                         "zstd level (22 = --ultra -22)")};
  e.frontier_sweep = {step_sweep()};
  e.peer = true;
  e.libraries = {{"zstd", fmt::format("{} (runtime), {} (header)", ZSTD_versionString(), ZSTD_VERSION_STRING)}};
  e.seed_options = {{}, {{"step", "1"}}, {{"step", "4096"}}};
  return e;
}

}  // namespace bap::peers
