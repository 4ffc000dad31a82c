// quant-xz: the closed-loop quantised differences (quantized.h), as a raw LZMA2 stream at preset
// 9|extreme (liblzma), with the dictionary capped at the input's size (a larger one gains nothing).
#include <fmt/format.h>
#include <lzma.h>

#include "base/error.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"

namespace bap::peers {
namespace {

// LZMA2 packs 100 MB of zeros into about 14.7 KB (6,800:1); nothing compresses further.
constexpr std::uint64_t kLzmaMaxRatio = 1u << 13;

// The same filter chain on both sides: it depends only on the preset and the raw size.
lzma_options_lzma lzma_options(std::uint32_t preset, std::size_t raw_bytes) {
  lzma_options_lzma o;
  if (lzma_lzma_preset(&o, preset)) throw UsageError(fmt::format("quant-xz: preset {} rejected by liblzma", preset));
  const std::uint32_t want = std::max<std::uint32_t>(LZMA_DICT_SIZE_MIN, static_cast<std::uint32_t>(raw_bytes));
  o.dict_size = std::min(o.dict_size, want);
  return o;
}

class QuantXz final : public QuantCodec {
 public:
  QuantXz(int step, int preset, bool extreme)
      : QuantCodec("quant-xz", kMagicQuantXz, step), preset_(preset), extreme_(extreme) {}
  std::string describe() const override {
    return fmt::format("step={} unit=1e-5rad lzma2 preset={}{} raw (liblzma {})", step(), preset_, extreme_ ? "e" : "",
                       lzma_version_string());
  }

 protected:
  std::uint8_t variant() const override { return static_cast<std::uint8_t>(preset_ | (extreme_ ? 0x80 : 0)); }
  std::vector<std::byte> compress(std::span<const std::byte> raw, int) const override {
    lzma_options_lzma o = lzma_options(static_cast<std::uint32_t>(preset_) | (extreme_ ? LZMA_PRESET_EXTREME : 0), raw.size());
    lzma_filter filters[] = {{LZMA_FILTER_LZMA2, &o}, {LZMA_VLI_UNKNOWN, nullptr}};
    std::vector<std::byte> out(raw.size() + raw.size() / 16 + 1024);
    std::size_t pos = 0;
    const lzma_ret r = lzma_raw_buffer_encode(filters, nullptr, reinterpret_cast<const std::uint8_t*>(raw.data()),
                                              raw.size(), reinterpret_cast<std::uint8_t*>(out.data()), &pos, out.size());
    if (r != LZMA_OK) throw std::runtime_error(fmt::format("quant-xz: lzma_raw_buffer_encode failed ({})", static_cast<int>(r)));
    out.resize(pos);
    return out;
  }
  void decompress(const Header& h, std::span<const std::byte> payload, std::span<std::byte> raw_out,
                  const std::string& file) const override {
    const std::uint32_t preset = (h.variant & 0x0f) | ((h.variant & 0x80) ? LZMA_PRESET_EXTREME : 0);
    if ((h.variant & 0x70) || (h.variant & 0x0f) > 9)
      throw InputError::at_byte(file, 7, fmt::format("bad preset byte 0x{:02x}", h.variant));
    lzma_options_lzma o = lzma_options(preset, raw_out.size());
    lzma_filter filters[] = {{LZMA_FILTER_LZMA2, &o}, {LZMA_VLI_UNKNOWN, nullptr}};
    std::size_t in_pos = 0, out_pos = 0;
    const lzma_ret r = lzma_raw_buffer_decode(filters, nullptr, reinterpret_cast<const std::uint8_t*>(payload.data()),
                                              &in_pos, payload.size(), reinterpret_cast<std::uint8_t*>(raw_out.data()),
                                              &out_pos, raw_out.size());
    if ((r != LZMA_OK && r != LZMA_STREAM_END) || out_pos != raw_out.size() || in_pos != payload.size())
      throw InputError::at_byte(file, h.payload_offset + in_pos,
                                fmt::format("LZMA2 payload does not decode to {} bytes (liblzma code {}, {} bytes out)",
                                            raw_out.size(), static_cast<int>(r), out_pos));
  }
  std::uint64_t max_raw_per_payload_byte() const override { return kLzmaMaxRatio; }

 private:
  int preset_;
  bool extreme_;
};

}  // namespace

CodecEntry quant_xz_codec_entry() {
  CodecEntry e;
  e.name = "quant-xz";
  e.summary = "peer: mpeg4's closed-loop quantised differences, column-major int16/int32, LZMA2 preset 9e";
  e.extension = ".qxz";
  e.magic = kMagicQuantXz;
  e.build = [](const OptionValues& o) -> std::unique_ptr<Codec> {
    std::string digits = o.text("preset");
    const bool extreme = digits.back() == 'e';
    if (extreme) digits.pop_back();
    return std::make_unique<QuantXz>(o.integer("step"), std::stoi(digits), extreme);
  };
  std::vector<std::string> presets;
  for (int p = 0; p <= 9; ++p) presets.insert(presets.end(), {std::to_string(p), std::to_string(p) + "e"});
  OptionSpec preset = choice_option("preset", presets, "9e", "xz preset; a trailing e is --extreme");
  preset.value_name = "0..9[e]";
  e.options = {step_option(), preset};
  e.frontier_sweep = {step_sweep()};
  e.peer = true;
  e.libraries = {{"liblzma", fmt::format("{} (runtime), {} (header)", lzma_version_string(), LZMA_VERSION_STRING)}};
  e.seed_options = {{}, {{"step", "1"}}, {{"step", "4096"}}};
  return e;
}

}  // namespace bap::peers
