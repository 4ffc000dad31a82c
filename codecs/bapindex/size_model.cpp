#include "codecs/bapindex/size_model.h"

namespace bap::bapindex {

std::size_t d_rows(const Shape& s) { return s.n > 0 ? s.n - 1 : 0; }

std::size_t effective_nd(const Shape& s) {
  const std::size_t rows = d_rows(s);
  if (s.nd == 0) return rows > 0 ? rows : 1;
  return s.nd;
}

std::size_t segment_count(const Shape& s) {
  const std::size_t rows = d_rows(s), nd = effective_nd(s);
  return (rows + nd - 1) / nd;
}

std::size_t segment_index_bytes(const Shape& s, std::size_t rows) {
  const std::size_t indexed = s.m - s.fdf;
  if (s.packed) return (rows * indexed * static_cast<std::size_t>(s.bits) + 7) / 8;
  return rows * indexed * index_bytes(s.bits);
}

SizeBreakdown size_breakdown(const Shape& s) {
  SizeBreakdown b;
  b.header = kHeaderFixedBytes + 4 * s.m + order_bytes(s);  // eq. 2: I costs 4m
  b.trailer = kTrailerBytes;
  const std::size_t rows = d_rows(s), nd = effective_nd(s), segs = segment_count(s);
  const std::size_t table = std::size_t{4} << s.bits;  // 4·2^b
  b.tables = segs * (table + kSegmentOverheadBytes);
  b.float_columns = 4 * s.fdf * rows;
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t r = k + 1 < segs ? nd : rows - (segs - 1) * nd;
    b.payload += segment_index_bytes(s, r);
  }
  return b;
}

std::size_t size_model(const Shape& s, std::size_t c1) {
  SizeBreakdown b = size_breakdown(s);
  const std::size_t segs = segment_count(s);
  return b.tables - segs * kSegmentOverheadBytes + segs * c1 + b.float_columns + b.payload + 4 * s.m +
         order_bytes(s);
}

std::size_t file_bytes(const Shape& s) { return size_breakdown(s).total(); }

std::size_t paper_size_model(std::size_t n, std::size_t m, std::size_t fdf, int bits, std::size_t nd, std::size_t c1) {
  const std::size_t segs = (n + nd - 1) / nd;  // eq. 4 counts n rows per ⌈n/nd⌉ segments of nd rows
  return segs * ((std::size_t{4} << bits) + c1 + nd * (4 * fdf + index_bytes(bits) * (m - fdf))) + 4 * m;
}

}  // namespace bap::bapindex
