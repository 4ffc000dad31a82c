// The encoder: the shared verified steps, then per column a predictor, a
// first-row range and per block a width; rows packed LSB first, each starting
// on a byte.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <stdexcept>

#include "codecs/bounded/impl/steps.h"
#include "codecs/bounded/impl/verified_steps.h"
#include "codecs/bounded_pack/bounded_pack.h"
#include "codecs/bounded_pack/impl/format.h"
#include "codecs/bounded_pack/impl/narrow.h"
#include "codecs/bounded_pack/impl/widths.h"
#include "base/error.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"

namespace bap::bounded_pack {
namespace {

using impl::Header;

int bits_of(std::uint32_t v) { return v == 0 ? 0 : 32 - std::countl_zero(v); }
std::uint32_t zigzag(std::int64_t v) {
  return static_cast<std::uint32_t>((v << 1) ^ (v >> 63));
}
// The residual as stored: r + ⌊2^w / 2⌋ − up (one subtract to undo).
std::uint32_t offset_binary(std::uint32_t z, int w, int up) {
  const std::int64_t r = (z & 1) ? -static_cast<std::int64_t>(z >> 1) - 1
                                 : static_cast<std::int64_t>(z >> 1);
  return static_cast<std::uint32_t>(
      r + (w > 0 ? std::int64_t{1} << (w - 1) : 0) - up);
}

// Appends values LSB first; flush() ends the row on a byte.
class BitWriter {
public:
  explicit BitWriter(std::vector<std::byte> &out) : out_(out) {}
  void put(std::uint32_t v, int bits) {
    acc_ |= std::uint64_t{v} << n_;
    n_ += bits;
    while (n_ >= 8) {
      out_.push_back(static_cast<std::byte>(acc_ & 0xff));
      acc_ >>= 8;
      n_ -= 8;
    }
  }
  void flush() {
    if (n_ > 0)
      out_.push_back(static_cast<std::byte>(acc_ & 0xff));
    acc_ = 0;
    n_ = 0;
  }

private:
  std::vector<std::byte> &out_;
  std::uint64_t acc_ = 0;
  int n_ = 0;
};

// Column c's zigzagged residuals, row-major per block: z[t] for t the frame
// (the block's first frame: 0).
struct ColumnResiduals {
  std::vector<std::uint32_t> z;    // n
  std::vector<std::uint8_t> width; // per block: its residuals' width
  std::vector<std::uint8_t> up;    // per block: the bias lowered by one
  bool flip = false; // the width fields carry `up` (FORMAT.md: column flag)
  // The stream's width floor and the bits of a block's width excess over it:
  // the narrowest block's width and the bits of the widest's excess, with at
  // most kMaxWidthBits bits and floor + 2^bits − 1 ≤ kMaxWidth (FORMAT.md);
  // blocks below the floor are widened to it.
  std::uint8_t floor = 0, excess_bits = 0;
  std::uint64_t bits = 0; // Σ rows × width, and the width fields
  int field_bits() const { return excess_bits + (flip ? 1 : 0); }
};

using impl::width_for;

// Floor and excess bits for the blocks' widths; the bits they cost.
void lay_out(ColumnResiduals &r, const Header &h) {
  const auto [lo, hi] = std::minmax_element(r.width.begin(), r.width.end());
  const int narrowest = *lo, widest = *hi;
  constexpr int kMaxExcess = (1 << impl::kMaxWidthBits) - 1;
  if (widest - narrowest > kMaxExcess) {
    r.excess_bits = impl::kMaxWidthBits;
    r.floor = static_cast<std::uint8_t>(widest - kMaxExcess);
  } else {
    r.excess_bits = static_cast<std::uint8_t>(
        bits_of(static_cast<std::uint32_t>(widest - narrowest)));
    r.floor = static_cast<std::uint8_t>(std::max(
        0, std::min(narrowest, impl::kMaxWidth - ((1 << r.excess_bits) - 1))));
  }
  r.bits = 0;
  for (std::uint32_t b = 0; b < h.blocks; ++b) {
    // A wider field at the same bias holds what the narrower one held.
    r.width[b] = std::max(r.width[b], r.floor);
    r.bits += std::uint64_t{h.rows(b) - 1} * r.width[b] + r.field_bits();
  }
}

ColumnResiduals residuals(const std::vector<std::int32_t> &k, std::uint32_t n,
                          std::uint32_t m, std::uint32_t c, const Header &h,
                          bool order2) {
  ColumnResiduals r;
  r.z.assign(n, 0);
  r.width.assign(h.blocks, 0);
  r.up.assign(h.blocks, 0);
  std::vector<std::int64_t> lo(h.blocks, 0), hi(h.blocks, 0);
  for (std::uint32_t b = 0; b < h.blocks; ++b) {
    const std::uint32_t f = h.first_frame(b), e = f + h.rows(b);
    for (std::uint32_t t = f + 1; t < e; ++t) {
      const std::int64_t k1 = k[std::size_t{t - 1} * m + c],
                         k2 = t >= f + 2 ? k[std::size_t{t - 2} * m + c] : k1;
      const std::int64_t pred = order2 ? 2 * k1 - k2 : k1;
      const std::int64_t e1 = std::int64_t{k[std::size_t{t} * m + c]} - pred;
      r.z[t] = zigzag(e1);
      lo[b] = t == f + 1 ? e1 : std::min(lo[b], e1);
      hi[b] = t == f + 1 ? e1 : std::max(hi[b], e1);
    }
    r.width[b] = static_cast<std::uint8_t>(width_for(lo[b], hi[b], 0));
  }
  lay_out(r, h);
  // With a bias bit in every width field: each block at its narrower bias.
  ColumnResiduals f = r;
  f.flip = true;
  for (std::uint32_t b = 0; b < h.blocks; ++b) {
    const int w0 = width_for(lo[b], hi[b], 0), w1 = width_for(lo[b], hi[b], 1);
    f.width[b] = static_cast<std::uint8_t>(std::min(w0, w1));
    f.up[b] = w1 < w0;
  }
  lay_out(f, h);
  return f.bits < r.bits ? f : r;
}

// Bits a PFOR escape would save on one block column: the best narrower width,
// each value above it costing 8 bits of position plus the full width, and 8
// bits for the count.
std::uint64_t escape_saving(const std::uint32_t *z, std::uint32_t rows,
                            int width) {
  if (rows <= 2)
    return 0;
  const std::uint64_t plain = std::uint64_t{rows - 1} * width;
  std::uint64_t best = plain;
  for (int w = 0; w < width; ++w) {
    std::uint64_t exceptions = 0;
    for (std::uint32_t t = 1; t < rows; ++t)
      exceptions += bits_of(z[t]) > w;
    best = std::min(best,
                    std::uint64_t{rows - 1} * w + exceptions * (8 + width) + 8);
  }
  return plain - best;
}

// The stream for these k: per column a predictor, a first-row range and per
// block a width; rows packed LSB first, each starting on a byte.
Encoded pack(const Motion &m, const Params &p, const std::vector<std::int32_t> &k,
             const std::vector<std::uint8_t> &step_code, Header h,
             EncodeReport &rep) {
  const auto n = static_cast<std::uint32_t>(m.frames()),
             cols = static_cast<std::uint32_t>(m.dofs());
  std::vector<ColumnResiduals> res(cols);
  for (std::uint32_t c = 0; c < cols; ++c) {
    impl::Column &col = h.column[c];
    col.step_code = step_code[c];
    // The first rows hold k − kmin: their range, not the whole column's.
    std::int32_t lo = k[c], hi = k[c];
    for (std::uint32_t t = 0; t < n; t += h.block) {
      lo = std::min(lo, k[std::size_t{t} * cols + c]);
      hi = std::max(hi, k[std::size_t{t} * cols + c]);
    }
    col.kmin = lo;
    col.base_width =
        static_cast<std::uint8_t>(bits_of(static_cast<std::uint32_t>(hi - lo)));
    ColumnResiduals r1 = residuals(k, n, cols, c, h, false);
    ColumnResiduals r2 = residuals(k, n, cols, c, h, true);
    const bool use2 =
        p.predictor == Predictor::order2 ||
        (p.predictor == Predictor::automatic && r2.bits < r1.bits);
    res[c] = std::move(use2 ? r2 : r1);
    col.flags = static_cast<std::uint8_t>(
        (use2 ? impl::kOrder2 : 0) |
        (res[c].excess_bits << impl::kWidthBitsShift) |
        (res[c].flip ? impl::kBiasBit : 0));
    col.width_floor = res[c].floor;
    rep.order2_columns += use2;
    ++rep.columns;
  }

  std::vector<std::byte> payload;
  h.block_at.resize(h.blocks);
  const std::uint32_t base_bytes = h.base_row_bytes();
  for (std::uint32_t b = 0; b < h.blocks; ++b) {
    h.block_at[b] = static_cast<std::uint32_t>(payload.size());
    const std::uint32_t f = h.first_frame(b), rows = h.rows(b);
    BitWriter w(payload);
    for (std::uint32_t c = 0; c < cols; ++c)
      w.put(static_cast<std::uint32_t>(
                ((res[c].width[b] - h.column[c].width_floor)
                 << (res[c].flip ? 1 : 0)) |
                res[c].up[b]),
            res[c].field_bits());
    w.flush();
    for (std::uint32_t c = 0; c < cols; ++c)
      w.put(static_cast<std::uint32_t>(k[std::size_t{f} * cols + c] -
                                       h.column[c].kmin),
            h.column[c].base_width);
    w.flush();
    const std::size_t rows_at = payload.size();
    for (std::uint32_t t = f + 1; t < f + rows; ++t) {
      for (std::uint32_t c = 0; c < cols; ++c)
        w.put(offset_binary(res[c].z[t], res[c].width[b], res[c].up[b]),
              res[c].width[b]);
      w.flush();
    }
    rep.width_bytes += h.width_row_bytes();
    rep.base_bytes += base_bytes;
    rep.residual_bytes += payload.size() - rows_at;
    for (std::uint32_t c = 0; c < cols; ++c)
      rep.escape_saving_bytes +=
          escape_saving(res[c].z.data() + f, rows, res[c].width[b]);
  }
  rep.escape_saving_bytes /= 8;
  if (payload.size() > 0xFFFFFFF0u)
    throw UsageError("bounded-pack: payload above 4 GiB");
  for (const auto &r : res) // kMaxAbsK keeps every width within the decoder's
                            // u32 load; checked, not assumed
    if (*std::max_element(r.width.begin(), r.width.end()) > impl::kMaxWidth)
      throw UsageError(
          fmt::format("bounded-pack: a residual needs more than {} bits on {}",
                      impl::kMaxWidth, m.source));
  h.payload_bytes = static_cast<std::uint32_t>(payload.size());
  return impl::write_container(h, payload, rep.width_bytes);
}

} // namespace

Encoded encode(const Motion &m, const Params &p, EncodeReport *report) {
  bounded::impl::check_max_error(p.max_error_cm, "bounded-pack");
  if (p.block < 2 || p.block > static_cast<int>(impl::kMaxBlock))
    throw UsageError(fmt::format("bounded-pack: block {} must be in [2, {}]",
                                 p.block, impl::kMaxBlock));
  bounded::impl::check_motion(m, "bounded-pack", impl::kMaxFrames,
                              impl::kMaxDofs, impl::kMaxValues);
  bounded::impl::ScaleReport sr;
  const bounded::impl::VerifiedSteps s = bounded::impl::verified_steps(
      m, p.max_error_cm, p.verify, "bounded-pack", sr, impl::kMaxAbsK,
      bounded::impl::Arithmetic::f32_product);
  const auto n = static_cast<std::uint32_t>(m.frames()),
             cols = static_cast<std::uint32_t>(m.dofs());
  std::vector<std::int32_t> k;
  MotionMatrix recon;
  bounded::impl::quantize(m.X, s.steps.step, recon, &k,
                          bounded::impl::Arithmetic::f32_product);

  Header h;
  static_cast<bounded::impl::StreamHead &>(h) =
      bounded::impl::head_of(m, p.max_error_cm, s.steps.base);
  h.block = static_cast<std::uint32_t>(p.block);
  h.blocks = impl::block_count(n, h.block);
  h.column.resize(cols);
  EncodeReport rep;
  auto predict_order2 = [&](std::uint32_t c) {
    return p.predictor == Predictor::order2 ||
           (p.predictor == Predictor::automatic &&
            residuals(k, n, cols, c, h, true).bits <
                residuals(k, n, cols, c, h, false).bits);
  };
  const std::vector<std::int32_t> k_plain = p.narrow ? k : std::vector<std::int32_t>{};
  const double plain_max_cm = sr.measured_max_cm;
  if (p.narrow) {
    std::vector<bool> order2(cols);
    for (std::uint32_t c = 0; c < cols; ++c)
      order2[c] = predict_order2(c);
    const double mpu = m.skeleton.metres_per_unit;
    const double target = p.max_error_cm / 100 / mpu * (1 - 1e-9);
    impl::NarrowReport nr;
    impl::narrow_blocks(m, s.steps.step, order2, h.block, target,
                        impl::kMaxAbsK, k, nr);
    rep.narrowed = nr.kept;
    rep.narrow_tried = nr.tried;
    // The guarantee is the measured error of what is written: FK once more
    // over every frame, as the step search measured it.
    for (std::uint32_t t = 0; t < n; ++t)
      for (std::uint32_t c = 0; c < cols; ++c)
        recon(t, c) = bounded::impl::value_of(
            k[std::size_t{t} * cols + c], s.steps.step[c],
            bounded::impl::Arithmetic::f32_product);
    const ForwardKinematics fk(m.skeleton);
    const double max_units =
        distortion(fk.positions(m.X), fk.positions(recon), mpu).max_error;
    if (max_units > target)
      throw std::logic_error(fmt::format(
          "bounded-pack: narrowing broke the bound on {} ({} > {} units)",
          m.source, max_units, target));
    sr.measured_max_cm = max_units * mpu * 100;
  }
  // Narrowing nearly always shrinks a stream, but a block's widths moving
  // apart can cost more excess bits than the rows save: keep the smaller.
  EncodeReport plain_rep = rep;
  Encoded out = pack(m, p, k, s.steps.code, h, rep);
  if (p.narrow) {
    Encoded plain = pack(m, p, k_plain, s.steps.code, h, plain_rep);
    if (plain.bytes.size() <= out.bytes.size()) {
      out = std::move(plain);
      rep = plain_rep;
      rep.narrowed = 0;
      sr.measured_max_cm = plain_max_cm;
    }
  }
  rep.bound_cm = sr.bound_cm;
  rep.measured_max_cm = sr.measured_max_cm;
  rep.final_scale = sr.final_scale;
  rep.bound_scale = sr.bound_scale;
  rep.search_steps = sr.search_steps;
  if (report)
    *report = rep;
  return out;
}

} // namespace bap::bounded_pack
