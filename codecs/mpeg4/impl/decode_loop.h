#pragma once
// The MPEG-4 decode loop, shared by the timed decoder (decode.cpp) and its counting variant
// (decode_traffic.cpp). A Policy supplies the two entropy decoders and the per-step tallies; the
// timed decoder's tallies are empty and inline away, so it carries no counters.
#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "base/error.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/motion/motion.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/impl/units.h"

namespace bap::mpeg4::impl {

constexpr std::int64_t kMaxAbsRecon = std::int64_t{1} << 31;

// Per-column constants, laid out for the hot loop.
struct Columns {
  std::vector<std::int64_t> recon;
  std::vector<std::int32_t> step, min, escape;
  std::vector<double> factor;
};

inline void check_output_shape(const Header& h, const MotionMatrix& out, const std::string& file) {
  if (out.rows() != static_cast<Eigen::Index>(h.frames) || out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(fmt::format("mpeg4: output is {}×{} but {} holds {}×{}", out.rows(), out.cols(), file, h.frames,
                                 h.dofs));
}

// Frames first+1 .. stop−1 of a segment. The end-of-payload check runs only when stop is the
// segment's end: a sampler stops early, after the frame it wants.
template <class Decoder, class Policy>
void decode_segment(Decoder& d, const Header& h, Columns& col, std::uint32_t first, std::uint32_t stop, bool whole,
                    MotionMatrix& out, const std::string& file, std::size_t segment_at, Policy& policy) {
  const std::size_t m = h.dofs;
  float* row = out.data() + std::size_t{first} * m;
  for (std::uint32_t t = first + 1; t < stop; ++t) {
    row += m;
    d.begin_frame();
    for (std::size_t c = 0; c < m; ++c) {
      const int s = d.symbol(c);
      std::int64_t level;
      if (s != col.escape[c]) {
        level = std::int64_t{s} + col.min[c];
      } else {
        level = unzigzag(d.raw());
        if (std::abs(col.recon[c] + level * col.step[c]) > kMaxAbsRecon)
          throw InputError::at_byte(file, segment_at,
                                    fmt::format("frame {} column {}: escaped value drives the reconstruction out of range",
                                                t, c));
      }
      col.recon[c] += level * col.step[c];
      row[c] = from_units(col.recon[c], col.factor[c]);
    }
    policy.p_frame(m);
    d.end_frame();
  }
  if (whole) d.finish();
}

// What decoding needs besides the header: the per-column constants and the adaptive models,
// allocated once (a sampler reuses them for every pose).
struct DecodeState {
  Columns col;
  fba::ModelSet fba_models;
  rc::ModelSet rc_models;
  explicit DecodeState(const Header& h) {
    const std::size_t m = h.dofs;
    col.recon.resize(m);
    col.step.assign(h.step.begin(), h.step.end());
    col.min.assign(h.range_min.begin(), h.range_min.end());
    col.escape.assign(h.range_size.begin(), h.range_size.end());
    col.factor.resize(m);
    std::vector<int> symbols(m);
    for (std::size_t c = 0; c < m; ++c) {
      col.factor[c] = from_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
      symbols[c] = h.range_size[c] + 1;
    }
    if (h.backend == Backend::fba)
      fba_models = fba::ModelSet(symbols);
    else
      rc_models = rc::ModelSet(symbols);
  }
};

// Segment s (its intra row, then its P-frames through the backend's adaptive models, reset at the
// I-frame) into its rows of out, through frame stop − 1.
// Policy: fba(models, decoder) and range(models, decoder) wrap the entropy decoders; intra_row(m),
// models_reset() and p_frame(m) are told each step.
template <class Policy>
void decode_one_segment(std::span<const std::byte> bytes, const Header& h, std::uint32_t s, std::uint32_t stop,
                        DecodeState& st, MotionMatrix& out, const std::string& file, Policy& policy) {
  const std::size_t m = h.dofs;
  Columns& col = st.col;
  const std::uint32_t first = h.segment_first_frame(s), end = h.segment_end_frame(s);
  const std::byte* intra = bytes.data() + h.intra_offset + std::size_t{s} * m * 4;
  float* row = out.data() + std::size_t{first} * m;
  for (std::size_t c = 0; c < m; ++c) {
    std::int32_t u;
    std::memcpy(&u, intra + c * 4, 4);
    col.recon[c] = u;
    row[c] = from_units(u, col.factor[c]);
  }
  policy.intra_row(m);
  const std::size_t at = h.payload_offset + h.segment_offset[s];
  const auto segment = bytes.subspan(at, h.segment_bytes(s));
  if (end - first - 1 == 0) {
    if (!segment.empty()) throw InputError::at_byte(file, at, fmt::format("segment {} holds one I-frame but has payload", s));
    return;
  }
  policy.models_reset();
  const bool whole = stop == end;
  if (h.backend == Backend::fba) {
    st.fba_models.reset_all();
    auto d = policy.fba(st.fba_models, fba::Decoder(segment, file, at));
    decode_segment(d, h, col, first, stop, whole, out, file, at, policy);
  } else {
    st.rc_models.reset_all();
    auto d = policy.range(st.rc_models, rc::Decoder(segment, file, at));
    decode_segment(d, h, col, first, stop, whole, out, file, at, policy);
  }
}

// Every segment, in order.
template <class Policy>
void decode_stream(std::span<const std::byte> bytes, const Header& h, MotionMatrix& out, const std::string& file,
                   Policy& policy) {
  check_output_shape(h, out, file);
  DecodeState st(h);
  for (std::uint32_t s = 0; s < h.segments; ++s)
    decode_one_segment(bytes, h, s, h.segment_end_frame(s), st, out, file, policy);
}

}  // namespace bap::mpeg4::impl
