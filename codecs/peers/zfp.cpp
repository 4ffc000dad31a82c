// zfp: the n×m matrix in mpeg4's units (1e-5 rad, 1e-5 length), as doubles, coded by zfp in
// fixed-accuracy mode (every value within `tolerance` units), 2D with time along zfp's fast axis.
#include <fmt/format.h>
#include <zfp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "base/error.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"
#include "codecs/peers/container.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"

namespace bap::peers {
namespace {

constexpr double kMinTolerance = 1e-3, kMaxTolerance = 1e6;

struct ZfpHandles {
  zfp_stream* zfp = nullptr;
  zfp_field* field = nullptr;
  bitstream* bits = nullptr;
  ~ZfpHandles() {
    if (bits) stream_close(bits);
    if (field) zfp_field_free(field);
    if (zfp) zfp_stream_close(zfp);
  }
};

// zfp's bit reader does not check the end of its buffer: decode from a copy padded to the
// largest stream these parameters allow, so a corrupt payload can read only zeros.
std::size_t max_stream_bytes(double tolerance, std::uint32_t n, std::uint32_t m) {
  ZfpHandles z;
  z.zfp = zfp_stream_open(nullptr);
  zfp_stream_set_accuracy(z.zfp, tolerance);
  z.field = zfp_field_2d(nullptr, zfp_type_double, n, m);
  return (zfp_stream_maximum_size(z.zfp, z.field) + 15) / 8 * 8 + 8;
}

class ZfpCodec final : public Codec {
 public:
  explicit ZfpCodec(double tolerance) : tolerance_(tolerance) {}
  std::string name() const override { return "zfp"; }
  std::string describe() const override {
    return fmt::format("tolerance={:g} units (1e-5rad) fixed-accuracy 2D double (zfp {})", tolerance_, ZFP_VERSION_STRING);
  }

  Encoded encode(const Motion& m) const override {
    mpeg4::Params p;
    const QuantizedColumns shape = quantize_columns(m, 1);  // validates values; gives the layout fields
    Header h = shape.header;
    h.magic = kMagicZfp;
    h.width = 8;
    h.knob = tolerance_;
    h.intra.clear();
    const std::size_t n = h.frames, cols = h.dofs;
    std::vector<double> units(n * cols);  // column-major: time is zfp's x (fast) axis
    for (std::size_t c = 0; c < cols; ++c) {
      const double f = mpeg4::impl::to_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
      for (std::size_t t = 0; t < n; ++t)
        units[c * n + t] = static_cast<double>(m.X(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(c))) * f;
    }
    ZfpHandles z;
    z.zfp = zfp_stream_open(nullptr);
    zfp_stream_set_accuracy(z.zfp, tolerance_);
    z.field = zfp_field_2d(units.data(), zfp_type_double, h.frames, h.dofs);
    std::vector<std::byte> buf(zfp_stream_maximum_size(z.zfp, z.field));
    z.bits = stream_open(buf.data(), buf.size());
    zfp_stream_set_bit_stream(z.zfp, z.bits);
    zfp_stream_rewind(z.zfp);
    const std::size_t size = zfp_compress(z.zfp, z.field);
    if (size == 0) throw std::runtime_error("zfp: zfp_compress failed");
    buf.resize(size);
    h.raw_bytes = static_cast<std::uint32_t>(n * cols * 8);
    return write_container("zfp", h, buf);
  }

  Header parse(std::span<const std::byte> bytes, const std::string& file) const {
    Header h = parse_header(bytes, file, kMagicZfp, "zfp", false, 0);
    if (h.width != 8) throw InputError::at_byte(file, 6, fmt::format("sample width {} is not 8", h.width));
    if (!(h.knob >= kMinTolerance && h.knob <= kMaxTolerance))
      throw InputError::at_byte(file, 48, fmt::format("tolerance {} outside [{}, {}]", h.knob, kMinTolerance, kMaxTolerance));
    if (std::uint64_t{h.frames} * h.dofs * 8 != h.raw_bytes)
      throw InputError::at_byte(file, 56, fmt::format("raw size {} is not {} × {} doubles", h.raw_bytes, h.frames, h.dofs));
    // zfp spends at least one bit on every 4×4 block.
    const std::uint64_t blocks = (std::uint64_t{h.frames} + 3) / 4 * ((h.dofs + 3) / 4);
    if (blocks > std::uint64_t{h.payload_bytes} * 8)
      throw InputError::at_byte(file, 60, fmt::format("{} zfp blocks cannot fit in {} payload bytes", blocks, h.payload_bytes));
    return h;
  }
  StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const override {
    return info_of(parse(bytes, file), "zfp");
  }

  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    const Header h = parse(bytes, file);
    if (out.rows() != h.frames || out.cols() != h.dofs)
      throw UsageError(fmt::format("zfp: output is {}×{}, the stream holds {}×{}", out.rows(), out.cols(), h.frames, h.dofs));
    const std::size_t padded = max_stream_bytes(h.knob, h.frames, h.dofs);
    if (h.payload_bytes > padded)
      throw InputError::at_byte(file, 60, fmt::format("payload of {} bytes exceeds zfp's largest stream ({})", h.payload_bytes, padded));
    std::vector<std::byte> buf(padded);  // zero-filled past the payload
    std::memcpy(buf.data(), bytes.data() + h.payload_offset, h.payload_bytes);
    const std::size_t n = h.frames, cols = h.dofs;
    std::vector<double> units(n * cols);
    ZfpHandles z;
    z.zfp = zfp_stream_open(nullptr);
    zfp_stream_set_accuracy(z.zfp, h.knob);
    z.field = zfp_field_2d(units.data(), zfp_type_double, h.frames, h.dofs);
    z.bits = stream_open(buf.data(), buf.size());
    zfp_stream_set_bit_stream(z.zfp, z.bits);
    zfp_stream_rewind(z.zfp);
    const std::size_t used = zfp_decompress(z.zfp, z.field);
    if (used == 0 || used > h.payload_bytes + 8)
      throw InputError::at_byte(file, h.payload_offset, fmt::format("zfp payload does not decode ({} of {} bytes read)", used, h.payload_bytes));
    for (std::size_t c = 0; c < cols; ++c) {
      const double f = mpeg4::impl::from_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
      for (std::size_t t = 0; t < n; ++t) {
        const double v = units[c * n + t] * f;
        // Only a corrupt block gives a NaN or a value beyond float's range.
        out(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(c)) =
            std::abs(v) <= std::numeric_limits<float>::max() ? static_cast<float>(v) : 0.0f;
      }
    }
  }

 private:
  double tolerance_;
};

}  // namespace

CodecEntry zfp_codec_entry() {
  CodecEntry e;
  e.name = "zfp";
  e.summary = "peer: zfp fixed-accuracy over the n×m matrix in mpeg4's units (1e-5 rad), tolerance in units";
  e.extension = ".zfp";
  e.magic = kMagicZfp;
  e.build = [](const OptionValues& o) -> std::unique_ptr<Codec> {
    return std::make_unique<ZfpCodec>(o.number("tolerance"));
  };
  e.options = {number_option("tolerance", "FLOAT", "8", kMinTolerance, kMaxTolerance,
                             "largest error per value, in 1e-5 rad (and 1e-5 length) units (mpeg4 step q ↔ q/2)")};
  e.frontier_sweep = {{"tolerance", geometric_values(0.5, 8192, 2), geometric_values(2, 8192, 4)}};
  e.peer = true;
  e.libraries = {{"zfp", std::string(ZFP_VERSION_STRING) + " (header)"}};
  e.seed_options = {{}, {{"tolerance", "0.5"}}, {{"tolerance", "2048"}}};
  return e;
}

}  // namespace bap::peers
