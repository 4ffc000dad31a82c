// quant-rans: the closed-loop quantised differences (quantized.h), zig-zagged, coded by htscodecs'
// rANS 4x16 (order 0 or 1) in its 32-way interleaved form, whose decoder uses AVX2/AVX-512 where the
// CPU has them; `layout=planes` lets the library split the integers into byte planes (its STRIPE mode).
#include <fmt/format.h>
extern "C" {  // its header declares no C linkage
#include <htscodecs/htscodecs.h>
}
#include <htscodecs/rANS_static4x16.h>

#include <cstring>

#include "base/error.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"

namespace bap::peers {
namespace {

template <class U, class S>
void zigzag_in_place(std::span<std::byte> raw) {
  for (std::size_t i = 0; i + sizeof(S) <= raw.size(); i += sizeof(S)) {
    S v;
    std::memcpy(&v, raw.data() + i, sizeof(S));
    const U z = static_cast<U>((static_cast<U>(v) << 1) ^ static_cast<U>(v < 0 ? ~U{0} : U{0}));
    std::memcpy(raw.data() + i, &z, sizeof(U));
  }
}
template <class U, class S>
void unzigzag_in_place(std::span<std::byte> raw) {
  for (std::size_t i = 0; i + sizeof(U) <= raw.size(); i += sizeof(U)) {
    U z;
    std::memcpy(&z, raw.data() + i, sizeof(U));
    const U u = static_cast<U>((z >> 1) ^ (~(z & 1) + 1));
    std::memcpy(raw.data() + i, &u, sizeof(U));
  }
}

class QuantRans final : public QuantCodec {
 public:
  QuantRans(int step, int order, bool planes)
      : QuantCodec("quant-rans", kMagicQuantRans, step), order_(order), planes_(planes) {}
  std::string describe() const override {
    return fmt::format("step={} unit=1e-5rad zigzag rANS4x16 order={} x32{}", step(), order_,
                       planes_ ? " byte-planes" : "");
  }

 protected:
  std::uint8_t variant() const override { return static_cast<std::uint8_t>(order_ | (planes_ ? 2 : 0)); }
  std::vector<std::byte> compress(std::span<const std::byte> raw, int width) const override {
    std::vector<std::byte> z(raw.begin(), raw.end());
    if (width == 2)
      zigzag_in_place<std::uint16_t, std::int16_t>(z);
    else
      zigzag_in_place<std::uint32_t, std::int32_t>(z);
    int order = order_ | RANS_ORDER_X32;
    if (planes_) order |= RANS_ORDER_STRIPE | (width << 8);
    auto* in = reinterpret_cast<unsigned char*>(z.data());
    const auto n = static_cast<unsigned>(z.size());
    std::vector<std::byte> out(rans_compress_bound_4x16(n, order));
    unsigned out_size = static_cast<unsigned>(out.size());
    if (!rans_compress_to_4x16(in, n, reinterpret_cast<unsigned char*>(out.data()), &out_size, order))
      throw std::runtime_error("quant-rans: rans_compress_to_4x16 failed");
    out.resize(out_size);
    return out;
  }
  void decompress(const Header& h, std::span<const std::byte> payload, std::span<std::byte> raw_out,
                  const std::string& file) const override {
    if (h.variant > 3) throw InputError::at_byte(file, 7, fmt::format("bad rANS variant byte {}", h.variant));
    unsigned out_size = static_cast<unsigned>(raw_out.size());
    // htscodecs reads its own header and checks it against out_size; it never writes past it.
    auto* in = const_cast<unsigned char*>(reinterpret_cast<const unsigned char*>(payload.data()));
    if (!rans_uncompress_to_4x16(in, static_cast<unsigned>(payload.size()),
                                 reinterpret_cast<unsigned char*>(raw_out.data()), &out_size) ||
        out_size != raw_out.size())
      throw InputError::at_byte(file, h.payload_offset,
                                fmt::format("rANS payload does not decode to {} bytes", raw_out.size()));
    if (h.width == 2)
      unzigzag_in_place<std::uint16_t, std::int16_t>(raw_out);
    else
      unzigzag_in_place<std::uint32_t, std::int32_t>(raw_out);
  }
  // A run of one symbol costs rANS no bits: the stream length bounds nothing (kMaxCells does).
  std::uint64_t max_raw_per_payload_byte() const override { return 0; }

 private:
  int order_;
  bool planes_;
};

}  // namespace

CodecEntry quant_rans_codec_entry() {
  CodecEntry e;
  e.name = "quant-rans";
  e.summary = "peer: mpeg4's closed-loop quantised differences, zig-zagged, htscodecs rANS 4x16 (order 0/1, SIMD decode)";
  e.extension = ".qra";
  e.magic = kMagicQuantRans;
  e.build = [](const OptionValues& o) -> std::unique_ptr<Codec> {
    return std::make_unique<QuantRans>(o.integer("step"), o.integer("order"), o.text("layout") == "planes");
  };
  e.options = {step_option(), int_option("order", "1", 0, 1, "rANS context order"),
               choice_option("layout", {"planes", "bytes"}, "planes",
                             "byte planes (htscodecs STRIPE) or the little-endian bytes")};
  // Order 1 over the steps, then order 0 (reduced: order 1 only).
  e.frontier_sweep = {{"order", {"1", "0"}, {"1"}}, step_sweep()};
  e.peer = true;
  e.libraries = {{"htscodecs", std::string(htscodecs_version()) + " (runtime)"}};
  e.seed_options = {{}, {{"order", "0"}}, {{"layout", "bytes"}}, {{"step", "1"}, {"order", "0"}, {"layout", "bytes"}}};
  return e;
}

}  // namespace bap::peers
