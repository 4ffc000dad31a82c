#include "codecs/bapindex/decode_traffic.h"

#include "codecs/bapindex/bapindex.h"

namespace bap::bapindex {

DecodeTraffic count_decode_traffic(std::span<const std::byte> bytes, const std::string& file) {
  const Header h = read_header(bytes, file);
  const Shape s = h.shape();
  const std::uint64_t n = h.n, m = h.m, fdf = h.fdf, w = m - fdf;
  DecodeTraffic t;
  t.method = "counting decoder codecs/bapindex/decode_traffic.cpp";
  t.frames = n;
  t.values = n * m;
  // read_header: the fixed fields, then the checksum pass over the body, then the stored checksum.
  t.stream_bytes_read = kHeaderFixedBytes + (bytes.size() - kTrailerBytes) + kTrailerBytes;
  t.stream_bytes_read += 4 * m;     // I, copied to the first output row
  t.output_bytes_written += 4 * m;
  // One index load per value: a byte, a u16, or (packed) a 4-byte word shifted and masked.
  const std::uint64_t index_load = h.pack ? 4 : (h.bits <= 8 ? 1 : 2);
  const std::uint64_t table = std::uint64_t{4} << h.bits;
  const std::size_t rows_total = n - 1, nd = effective_nd(s), segs = segment_count(s);
  for (std::size_t k = 0; k < segs; ++k) {
    const std::uint64_t rows = k + 1 < segs ? nd : rows_total - k * nd;
    t.stream_bytes_read += 4;                 // the segment word
    t.table_bytes_read += table;              // check_table: every entry once
    t.stream_bytes_read += rows * fdf * 4;    // float columns, copied
    t.output_bytes_written += rows * fdf * 4;
    t.index_bytes_read += rows * w * index_load;
    t.table_bytes_read += rows * w * 4;       // one 4-byte entry per lookup
    t.state_bytes_read += rows * w * 4;       // the previous row's value it adds to
    t.output_bytes_written += rows * w * 4;
  }
  return t;
}

}  // namespace bap::bapindex
