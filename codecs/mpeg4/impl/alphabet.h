#pragma once
// Each column's alphabet: the residual range [min, min + size) coded as symbols 0..size−1, plus an
// escape symbol (index size) for values outside it, sent raw.
#include <cstdint>
#include <vector>

namespace bap::mpeg4::impl {

inline constexpr int kMaxAlphabet = 4096;                 // escape included: well under 16383
inline constexpr std::int32_t kMaxRangeMin = 1 << 20;  // |min| bound: keeps the decoder in int64 over 2^26 frames

struct ColumnRange {
  std::int32_t min = 0;
  int size = 1;  // symbols besides the escape
};

// Trims rare outliers (Euler wraps, root jumps) out of the range when widening the alphabet for
// them would cost more, under a simple model of the adaptive coder, than escaping them.
// `values` is scratch: it is sorted in place.
ColumnRange choose_range(std::vector<std::int32_t>& values);

}  // namespace bap::mpeg4::impl
