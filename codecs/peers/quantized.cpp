#include "codecs/peers/quantized.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "base/error.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::peers {

QuantizedColumns quantize_columns(const Motion& m, int step) {
  mpeg4::Params p;
  p.step = step;
  const mpeg4::Quantized q = mpeg4::quantize(m, p);  // validates the step, the values and the shape
  const auto n = static_cast<std::size_t>(q.frames), cols = static_cast<std::size_t>(q.dofs);
  QuantizedColumns out;
  Header& h = out.header;
  h.frames = static_cast<std::uint32_t>(n);
  h.dofs = static_cast<std::uint32_t>(cols);
  h.fps = m.fps;
  h.skeleton_hash = m.skeleton.layout_hash();
  h.angle_unit_rad = mpeg4::kAngleUnitRad;
  h.translation_unit = p.translation_unit;
  h.knob = step;
  h.rotation = q.rotation;
  h.intra.assign(q.units.begin(), q.units.begin() + static_cast<std::ptrdiff_t>(cols));
  bool fits16 = true;
  for (std::size_t i = cols; i < q.residual.size(); ++i)
    fits16 = fits16 && q.residual[i] >= std::numeric_limits<std::int16_t>::min() &&
             q.residual[i] <= std::numeric_limits<std::int16_t>::max();
  h.width = fits16 ? 2 : 4;
  const std::size_t rows = n - 1;
  out.raw.resize(rows * cols * h.width);
  for (std::size_t c = 0; c < cols; ++c)
    for (std::size_t t = 0; t < rows; ++t) {
      const std::int32_t v = q.residual[(t + 1) * cols + c];
      std::byte* at = out.raw.data() + (c * rows + t) * h.width;
      if (fits16) {
        const auto s = static_cast<std::int16_t>(v);
        std::memcpy(at, &s, 2);
      } else {
        std::memcpy(at, &v, 4);
      }
    }
  h.raw_bytes = static_cast<std::uint32_t>(out.raw.size());
  return out;
}

namespace {
template <class T>
void reconstruct_as(const Header& h, std::span<const std::byte> raw, MotionMatrix& out) {
  const std::size_t rows = h.frames - 1, cols = h.dofs;
  for (std::size_t c = 0; c < cols; ++c) {
    const double f = mpeg4::impl::from_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
    const auto step = static_cast<std::uint64_t>(h.knob);
    // Unsigned, wrapping arithmetic: a corrupt stream gives garbage, never undefined behaviour.
    std::uint64_t recon = static_cast<std::uint64_t>(static_cast<std::int64_t>(h.intra[c]));
    out(0, static_cast<Eigen::Index>(c)) = mpeg4::impl::from_units(static_cast<std::int64_t>(recon), f);
    const std::byte* col = raw.data() + c * rows * sizeof(T);
    for (std::size_t t = 0; t < rows; ++t) {
      T v;
      std::memcpy(&v, col + t * sizeof(T), sizeof(T));
      recon += static_cast<std::uint64_t>(static_cast<std::int64_t>(v)) * step;
      out(static_cast<Eigen::Index>(t + 1), static_cast<Eigen::Index>(c)) =
          mpeg4::impl::from_units(static_cast<std::int64_t>(recon), f);
    }
  }
}
}  // namespace

void reconstruct(const Header& h, std::span<const std::byte> raw, MotionMatrix& out) {
  if (h.width == 2)
    reconstruct_as<std::int16_t>(h, raw, out);
  else
    reconstruct_as<std::int32_t>(h, raw, out);
}

Encoded QuantCodec::encode(const Motion& m) const {
  QuantizedColumns q = quantize_columns(m, step_);
  q.header.magic = magic_;
  q.header.variant = variant();
  const std::vector<std::byte> payload = compress(q.raw, q.header.width);
  return write_container(name_, q.header, payload);
}

Header QuantCodec::parse(std::span<const std::byte> bytes, const std::string& file) const {
  Header h = parse_header(bytes, file, magic_, name_.c_str(), true, max_raw_per_payload_byte());
  if (h.width != 2 && h.width != 4) throw InputError::at_byte(file, 6, fmt::format("sample width {} is not 2 or 4", h.width));
  if (h.knob < 1 || h.knob > mpeg4::kMaxStep || h.knob != std::floor(h.knob))
    throw InputError::at_byte(file, 48, fmt::format("step {} is not an integer in 1..{}", h.knob, mpeg4::kMaxStep));
  if (std::uint64_t{h.frames - 1} * h.dofs * h.width != h.raw_bytes)
    throw InputError::at_byte(file, 56, fmt::format("raw size {} is not {} rows × {} columns × {} bytes", h.raw_bytes,
                                                    h.frames - 1, h.dofs, h.width));
  return h;
}

StreamInfo QuantCodec::stream_info(std::span<const std::byte> bytes, const std::string& file) const {
  return info_of(parse(bytes, file), name_);
}

void QuantCodec::decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const {
  const Header h = parse(bytes, file);
  if (out.rows() != h.frames || out.cols() != h.dofs)
    throw UsageError(fmt::format("{}: output is {}×{}, the stream holds {}×{}", name_, out.rows(), out.cols(), h.frames,
                                 h.dofs));
  std::vector<std::byte> raw(h.raw_bytes);  // the library's output; bounded by parse_header
  if (!raw.empty()) decompress(h, payload_of(h, bytes), raw, file);
  reconstruct(h, raw, out);
}

OptionSpec step_option() {
  return int_option("step", "16", 1, 65535, "quantiser step in 1e-5 rad (and 1e-5 length) units, as mpeg4");
}

// Up to 16384 (beyond mpeg4's 4096) so the peers reach the 5 cm level of the equal-error table.
SweepDimension step_sweep() { return {"step", geometric_values(1, 16384, 2), geometric_values(4, 16384, 4)}; }

}  // namespace bap::peers
