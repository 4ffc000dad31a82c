#pragma once
// A width field's residual range (FORMAT.md: offset binary, with the bias bit
// one above it), shared by the encoder's packing and its narrowing.
#include <cstdint>
#include <utility>

namespace bap::bounded_pack::impl {

// The residuals w bits hold at bias ⌊2^w/2⌋ − up: [up − ⌊2^w/2⌋, up + 2^w − 1 − ⌊2^w/2⌋]
// (w = 0: just up).
inline std::pair<std::int64_t, std::int64_t> residuals_held(int w, int up) {
  const std::int64_t half = w > 0 ? std::int64_t{1} << (w - 1) : 0;
  return {up - half, up + (std::int64_t{1} << w) - 1 - half};
}

// The narrowest width for residuals in [lo, hi] at that bias.
inline int width_for(std::int64_t lo, std::int64_t hi, int up) {
  for (int w = 0;; ++w) {
    const auto [a, b] = residuals_held(w, up);
    if (lo >= a && hi <= b) return w;
  }
}

} // namespace bap::bounded_pack::impl
