// Entropy coding of the quantized residuals into the container.
#include <fmt/format.h>

#include <algorithm>

#include "base/error.h"

#include "codecs/entropy/entropy_stats.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/mpeg4/impl/alphabet.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4 {
namespace {

// Codes one segment's P-frames, row by row, column by column; `Coder` wraps a back end.
template <class Coder>
void code_segment(Coder& coder, const Quantized& q, const impl::Header& h, Eigen::Index first, Eigen::Index end,
                  CodingStats& st) {
  for (Eigen::Index t = first + 1; t < end; ++t) {
    for (Eigen::Index c = 0; c < q.dofs; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      const std::int32_t level = q.residual[static_cast<std::size_t>(t * q.dofs + c)];
      const std::int64_t symbol = std::int64_t{level} - h.range_min[cu];
      if (symbol >= 0 && symbol < h.range_size[cu]) {
        coder.symbol(cu, static_cast<int>(symbol));
      } else {
        coder.symbol(cu, h.range_size[cu]);  // escape, then the raw value
        coder.raw(impl::zigzag(level));
        ++st.escapes;
      }
    }
    coder.end_frame();
  }
}

struct FbaCoder {
  fba::ModelSet& models;
  fba::Encoder enc;
  void symbol(std::size_t c, int s) { enc.encode(models[c], s); }
  void raw(std::uint32_t z) {
    for (int shift = 24; shift >= 0; shift -= 8) enc.encode_uniform_byte(static_cast<std::uint8_t>(z >> shift));
  }
  void end_frame() { enc.end_frame(); }
};

struct RangeCoder {
  rc::ModelSet& models;
  rc::Encoder enc;
  void symbol(std::size_t c, int s) { enc.encode(models[c], s); }
  void raw(std::uint32_t z) {
    enc.encode_raw16(static_cast<std::uint16_t>(z >> 16));
    enc.encode_raw16(static_cast<std::uint16_t>(z));
  }
  void end_frame() {}  // one flush per segment
};

}  // namespace

Encoded encode(const Motion& m, const Params& p, CodingStats* stats) {
  const Quantized q = quantize(m, p);
  const auto cols = static_cast<std::size_t>(q.dofs);
  impl::Header h;
  h.backend = p.backend;
  h.frames = static_cast<std::uint32_t>(q.frames);
  h.dofs = static_cast<std::uint32_t>(q.dofs);
  if (q.frames > impl::kMaxFrames || cols > impl::kMaxDofs ||
      static_cast<std::uint64_t>(q.frames) * cols > impl::kMaxValues)
    throw UsageError(fmt::format("mpeg4: {} frames × {} dofs is more than the container holds", q.frames, cols));
  h.fps = m.fps;
  h.skeleton_hash = m.skeleton.layout_hash();
  h.angle_unit_rad = kAngleUnitRad;
  h.translation_unit = p.translation_unit;
  h.iframe_interval = static_cast<std::uint32_t>(p.iframe_interval);
  h.segments = impl::segment_count(h.frames, h.iframe_interval);
  h.rotation = q.rotation;
  h.step.assign(q.steps.begin(), q.steps.end());

  // Entropy statistics (a sort per column, a log2 per symbol) only when asked: timed encodes skip them.
  CodingStats st;
  std::vector<std::int32_t> all, column;
  for (std::size_t c = 0; c < cols; ++c) {
    column.clear();
    for (Eigen::Index t = 0; t < q.frames; ++t)
      if (!q.is_iframe(t)) column.push_back(q.residual[static_cast<std::size_t>(t) * cols + c]);
    if (stats) {
      st.order0_bits += order0_bits(column);
      all.insert(all.end(), column.begin(), column.end());
    }
    const impl::ColumnRange r = impl::choose_range(column);
    h.range_min.push_back(r.min);
    h.range_size.push_back(static_cast<std::uint16_t>(r.size));
    st.max_alphabet = std::max<std::size_t>(st.max_alphabet, static_cast<std::size_t>(r.size) + 1);
  }
  if (stats) {
    st.symbols = all.size();
    st.order0_bits_pooled = order0_bits(all);
  }

  std::vector<int> symbols(cols);
  for (std::size_t c = 0; c < cols; ++c) symbols[c] = h.range_size[c] + 1;
  std::vector<std::byte> payload;
  std::vector<std::int32_t> intra;
  fba::ModelSet fba_models;
  rc::ModelSet rc_models;
  if (p.backend == Backend::fba)
    fba_models = fba::ModelSet(symbols);
  else
    rc_models = rc::ModelSet(symbols);
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const Eigen::Index first = h.segment_first_frame(s), end = h.segment_end_frame(s);
    h.segment_offset.push_back(static_cast<std::uint32_t>(payload.size()));
    intra.insert(intra.end(), q.units.begin() + first * q.dofs, q.units.begin() + (first + 1) * q.dofs);
    if (end - first < 2) continue;  // a lone I-frame codes nothing
    std::vector<std::byte> bytes;
    if (p.backend == Backend::fba) {
      fba_models.reset_all();  // one model per column, reset at each I-frame
      FbaCoder coder{fba_models, fba::Encoder(stats != nullptr)};
      code_segment(coder, q, h, first, end, st);
      st.ideal_adaptive_bits += coder.enc.ideal_bits();
      bytes = coder.enc.finish();
    } else {
      rc_models.reset_all();
      RangeCoder coder{rc_models, rc::Encoder(stats != nullptr)};
      code_segment(coder, q, h, first, end, st);
      st.ideal_adaptive_bits += coder.enc.ideal_bits();
      bytes = coder.enc.finish();
    }
    payload.insert(payload.end(), bytes.begin(), bytes.end());
  }
  if (payload.size() > 0xFFFFFFFFu) throw UsageError("mpeg4: payload above 4 GiB");
  h.payload_bytes = static_cast<std::uint32_t>(payload.size());
  if (stats) *stats = st;
  return impl::write_container(h, intra, payload);
}

}  // namespace bap::mpeg4
