// Decoding: per segment, the intra row, then P-frames through the entropy decoder.
#include <fmt/format.h>

#include <cstring>

#include "codecs/common/error.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4 {
namespace {

constexpr std::int64_t kMaxAbsRecon = std::int64_t{1} << 31;

struct FbaDecoder {
  fba::ModelSet& models;
  fba::Decoder dec;
  void begin_frame() { dec.begin_frame(); }
  int symbol(std::size_t c) { return dec.decode(models[c]); }
  std::uint32_t raw() {
    std::uint32_t z = 0;
    for (int i = 0; i < 4; ++i) z = (z << 8) | dec.decode_uniform_byte();
    return z;
  }
  void end_frame() { dec.end_frame(); }
  void finish() { dec.finish(); }
};

struct RangeDecoder {
  rc::ModelSet& models;
  rc::Decoder dec;
  void begin_frame() {}
  int symbol(std::size_t c) { return dec.decode(models[c]); }
  std::uint32_t raw() {
    const std::uint32_t hi = dec.decode_raw16();
    return (hi << 16) | dec.decode_raw16();
  }
  void end_frame() {}
  void finish() { dec.finish(); }
};

// Per-column constants, laid out for the hot loop.
struct Columns {
  std::vector<std::int64_t> recon;
  std::vector<std::int32_t> step, min, escape;
  std::vector<double> factor;
};

template <class Decoder>
void decode_segment(Decoder& d, const impl::Header& h, Columns& col, std::uint32_t first, std::uint32_t end,
                    MotionMatrix& out, const std::string& file, std::size_t segment_at) {
  const std::size_t m = h.dofs;
  float* row = out.data() + std::size_t{first} * m;
  for (std::uint32_t t = first + 1; t < end; ++t) {
    row += m;
    d.begin_frame();
    for (std::size_t c = 0; c < m; ++c) {
      const int s = d.symbol(c);
      std::int64_t level;
      if (s != col.escape[c]) {
        level = std::int64_t{s} + col.min[c];
      } else {
        level = impl::unzigzag(d.raw());
        if (std::abs(col.recon[c] + level * col.step[c]) > kMaxAbsRecon)
          throw InputError::at_byte(file, segment_at,
                                    fmt::format("frame {} column {}: escaped value drives the reconstruction out of range",
                                                t, c));
      }
      col.recon[c] += level * col.step[c];
      row[c] = impl::from_units(col.recon[c], col.factor[c]);
    }
    d.end_frame();
  }
  d.finish();
}

}  // namespace

StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  StreamInfo info;
  info.codec = impl::codec_name_of(h.backend);
  info.frames = h.frames;
  info.dofs = h.dofs;
  info.fps = h.fps;
  info.skeleton_hash = h.skeleton_hash;
  return info;
}

std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  std::size_t models = 0;
  for (std::uint16_t size : h.range_size) {
    const std::size_t symbols = std::size_t{size} + 1;
    models += h.backend == Backend::fba ? (symbols + 1) * 2   // descending cumulative table, u16
                                        : (2 * symbols + 1) * 2;  // frequencies + Fenwick tree, u16
  }
  // Per column: the reconstruction (i64), step, min, escape (i32) and unit factor (f64).
  return models + std::size_t{h.dofs} * (8 + 4 + 4 + 4 + 8);
}

void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  if (out.rows() != static_cast<Eigen::Index>(h.frames) || out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(fmt::format("mpeg4: output is {}×{} but {} holds {}×{}", out.rows(), out.cols(), file, h.frames,
                                 h.dofs));
  const std::size_t m = h.dofs;
  Columns col;
  col.recon.resize(m);
  col.step.assign(h.step.begin(), h.step.end());
  col.min.assign(h.range_min.begin(), h.range_min.end());
  col.escape.assign(h.range_size.begin(), h.range_size.end());
  col.factor.resize(m);
  std::vector<int> symbols(m);
  for (std::size_t c = 0; c < m; ++c) {
    col.factor[c] = impl::from_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
    symbols[c] = h.range_size[c] + 1;
  }
  fba::ModelSet fba_models;
  rc::ModelSet rc_models;
  if (h.backend == Backend::fba)
    fba_models = fba::ModelSet(symbols);
  else
    rc_models = rc::ModelSet(symbols);

  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const std::uint32_t first = h.segment_first_frame(s), end = h.segment_end_frame(s);
    const std::byte* intra = bytes.data() + h.intra_offset + std::size_t{s} * m * 4;
    float* row = out.data() + std::size_t{first} * m;
    for (std::size_t c = 0; c < m; ++c) {
      std::int32_t u;
      std::memcpy(&u, intra + c * 4, 4);
      col.recon[c] = u;
      row[c] = impl::from_units(u, col.factor[c]);
    }
    const std::size_t at = h.payload_offset + h.segment_offset[s];
    const auto segment = bytes.subspan(at, h.segment_bytes(s));
    const std::uint32_t p_frames = end - first - 1;
    if (p_frames == 0) {
      if (!segment.empty()) throw InputError::at_byte(file, at, fmt::format("segment {} holds one I-frame but has payload", s));
      continue;
    }
    if (h.backend == Backend::fba) {
      fba_models.reset_all();
      FbaDecoder d{fba_models, fba::Decoder(segment, file, at)};
      decode_segment(d, h, col, first, end, out, file, at);
    } else {
      rc_models.reset_all();
      RangeDecoder d{rc_models, rc::Decoder(segment, file, at)};
      decode_segment(d, h, col, first, end, out, file, at);
    }
  }
}

}  // namespace bap::mpeg4
