#pragma once
// The paper's size model T(FDF, b, nd) (eq. 2–4), on the true row count of d, and the exact
// overheads of the .bai format, so that file bytes == size_model(..., kSegmentOverheadBytes) + kFileOverheadBytes.
#include <cstddef>
#include <cstdint>

#include "codecs/codec.h"

namespace bap::bapindex {

// Format constants (FORMAT.md). c1 of eq. 2 is the per-segment word (row count and b).
inline constexpr std::size_t kHeaderFixedBytes = 60;     // header before I
inline constexpr std::size_t kTrailerBytes = 4;          // checksum (XXH3-64, low 32 bits)
inline constexpr std::size_t kFileOverheadBytes = kHeaderFixedBytes + kTrailerBytes;  // 64
inline constexpr std::size_t kSegmentOverheadBytes = 4;  // c1

struct Shape {
  std::size_t n = 0;    // frames (rows of X); d has n − 1 rows
  std::size_t m = 0;    // dofs
  std::size_t fdf = 0;  // float columns
  int bits = 8;         // b
  std::size_t nd = 0;   // rows of d per segment; 0 = n − 1 (one segment)
  bool packed = false;  // b·(m − FDF) bits per row, rounded up once per segment
  bool ordered = false; // a stored column order (FdfOrder::level): 2m bytes after I
};

// ⌈b/8⌉: bytes per stored index when not packed (eq. 3).
inline std::size_t index_bytes(int bits) { return static_cast<std::size_t>((bits + 7) / 8); }
// The stored column order: 2m bytes when s.ordered (counted with I in T and in the header).
inline std::size_t order_bytes(const Shape& s) { return s.ordered ? 2 * s.m : 0; }
// Rows of d (n − 1) and the number of segments ⌈(n − 1)/nd⌉.
std::size_t d_rows(const Shape& s);
std::size_t effective_nd(const Shape& s);
std::size_t segment_count(const Shape& s);
// Index bytes of one segment of `rows` rows.
std::size_t segment_index_bytes(const Shape& s, std::size_t rows);

// eq. 2–4 on the true row counts: Σ_segments (4·2^b + c1 + rows·(4·FDF + ⌈b/8⌉·(m − FDF))) + 4m
// (+ 2m for a stored column order),
// the last segment holding the remaining rows. With `packed`, rows·⌈b/8⌉·(m − FDF) becomes
// ⌈rows·b·(m − FDF)/8⌉.
std::size_t size_model(const Shape& s, std::size_t c1);
// The same, split the way Encoded::size is (header holds the fixed header + I, tables hold c1).
SizeBreakdown size_breakdown(const Shape& s);
// Bytes of a .bai file for this shape: size_model(s, kSegmentOverheadBytes) + kFileOverheadBytes.
std::size_t file_bytes(const Shape& s);
// The paper's eq. 4 as printed: ⌈n/nd⌉·(4·2^b + c1 + nd·(4·FDF + ⌈b/8⌉·(m − FDF))) + 4m.
std::size_t paper_size_model(std::size_t n, std::size_t m, std::size_t fdf, int bits, std::size_t nd, std::size_t c1);
// Raw float size 4·m·n, the budget base of eq. 6.
inline std::size_t raw_bytes(std::size_t n, std::size_t m) { return 4 * n * m; }

}  // namespace bap::bapindex
