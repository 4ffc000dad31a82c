// The encoder: I, then per segment c1, the table (sec. 3.2), the float columns and the indices.
#include <fmt/format.h>

#include <cassert>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/impl/bucketing.h"
#include "codecs/bapindex/impl/format.h"
#include "codecs/bapindex/impl/prepare.h"
#include "codecs/bapindex/impl/reconstruct.h"
#include "base/bytes.h"
#include "base/checksum.h"
#include "base/error.h"

namespace bap::bapindex {

namespace {

void put_header(ByteWriter& w, const Motion& mo, const Params& p, const Shape& s) {
  std::uint16_t flags = 0;
  if (s.ordered) flags |= impl::kFlagColumnOrder;
  if (p.pack) flags |= impl::kFlagPack;
  if (p.closed_loop) flags |= impl::kFlagClosedLoop;
  if (p.unwrap) flags |= impl::kFlagUnwrap;
  w.put<std::uint32_t>(kMagic);
  w.put<std::uint16_t>(kVersion);
  w.put<std::uint16_t>(flags);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(s.n));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(s.m));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(s.fdf));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(effective_nd(s)));
  w.put<std::uint8_t>(static_cast<std::uint8_t>(s.bits));
  w.put<std::uint8_t>(static_cast<std::uint8_t>(p.lut));
  w.put<std::uint16_t>(0);
  w.put<std::uint64_t>(mo.skeleton.layout_hash());
  w.put<double>(mo.fps);
  w.put<double>(p.rqt);
  w.put<double>(p.alpha);
}

// Little-endian, LSB-first bit writer for the --pack layout.
void put_packed(ByteWriter& w, const std::uint16_t* idx, std::size_t rows, std::size_t m, std::size_t fdf, int bits,
                std::size_t expected_bytes) {
  std::uint64_t acc = 0;
  int filled = 0;
  std::size_t written = 0;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = fdf; c < m; ++c) {
      acc |= static_cast<std::uint64_t>(idx[r * m + c]) << filled;
      filled += bits;
      while (filled >= 8) {
        w.put<std::uint8_t>(static_cast<std::uint8_t>(acc));
        acc >>= 8;
        filled -= 8;
        ++written;
      }
    }
  if (filled > 0) w.put<std::uint8_t>(static_cast<std::uint8_t>(acc)), ++written;
  assert(written == expected_bytes);
  (void)written;
  (void)expected_bytes;
}

// `mo` in stream column order; `order` (FdfOrder::level) maps stream columns to the motion's.
Encoded encode_columns(const Motion& mo, const Params& p, const std::vector<std::uint16_t>* order) {
  const impl::Prepared pr = impl::prepare(mo, p);
  const std::size_t n = pr.n, m = pr.m, fdf = static_cast<std::size_t>(p.fdf);
  const Shape s = shape_of(p, n, m);
  const SizeBreakdown size = size_breakdown(s);

  ByteWriter w;
  w.bytes().reserve(size.total());
  put_header(w, mo, p, s);
  for (std::size_t c = 0; c < m; ++c) w.put<float>(mo.X(0, static_cast<Eigen::Index>(c)));  // I
  if (order)
    for (std::uint16_t c : *order) w.put<std::uint16_t>(c);

  const std::size_t rows_total = n - 1, nd = effective_nd(s), segs = segment_count(s);
  const int K = 1 << p.bits;
  std::vector<impl::Entry> entries;
  std::vector<float> table(static_cast<std::size_t>(K));
  std::vector<std::uint16_t> idx;
  std::vector<float> xhat;  // closed loop only: the decoder's X̂
  std::vector<float> x(mo.X.data(), mo.X.data() + n * m);
  if (p.closed_loop) {
    xhat.assign(n * m, 0.0f);
    std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(m), xhat.begin());
  }
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t row0 = k * nd, rows = k + 1 < segs ? nd : rows_total - row0;
    impl::sorted_entries(pr.key.data(), row0, rows, m, entries);
    idx.assign(rows * m, 0);
    impl::SegmentInput in{entries, fdf, p.bits, p.lut, pr.d.data() + row0 * m, pr.level.data(), pr.weight.data()};
    impl::build_table(in, table.data(), idx.data());
    if (p.closed_loop) {
      impl::SegmentRows sr{table.data(), p.bits, m, fdf, rows, row0 + 1, x.data(), pr.xu.data()};
      impl::reconstruct_closed(sr, idx.data(), xhat.data());
    }
    w.put<std::uint32_t>(impl::segment_word(static_cast<std::uint32_t>(rows), p.bits));  // c1
    for (float t : table) w.put<float>(t);
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t c = 0; c < fdf; ++c) w.put<float>(x[(row0 + 1 + r) * m + c]);
    if (p.pack) {
      put_packed(w, idx.data(), rows, m, fdf, p.bits, segment_index_bytes(s, rows));
    } else if (p.bits <= 8) {
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = fdf; c < m; ++c) w.put<std::uint8_t>(static_cast<std::uint8_t>(idx[r * m + c]));
    } else {
      for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = fdf; c < m; ++c) w.put<std::uint16_t>(idx[r * m + c]);
    }
  }
  w.put<std::uint32_t>(checksum_xxh3_32(w.bytes()));
  if (w.size() != size.total())
    throw std::logic_error(fmt::format("bapindex: wrote {} bytes, size model says {}", w.size(), size.total()));
  Encoded e;
  e.codec = "bapindex";
  e.bytes = w.take();
  e.size = size;
  return e;
}

}  // namespace

Motion motion_in_order(const Motion& mo, const std::vector<std::uint16_t>& order) {
  Motion pm = mo;
  for (std::size_t j = 0; j < order.size(); ++j) {
    pm.X.col(static_cast<Eigen::Index>(j)) = mo.X.col(order[j]);
    pm.columns[j] = mo.columns[order[j]];
  }
  return pm;
}

Encoded encode(const Motion& mo, const Params& p) {
  if (p.fdf_order == FdfOrder::file) return encode_columns(mo, p, nullptr);
  if (mo.columns.size() != static_cast<std::size_t>(mo.dofs()))
    throw UsageError(fmt::format("{}: motion has {} columns but {} column levels", mo.source, mo.dofs(),
                                 mo.columns.size()));
  const std::vector<std::uint16_t> order = column_order(mo, p.fdf_order);
  return encode_columns(motion_in_order(mo, order), p, &order);
}

}  // namespace bap::bapindex
