#pragma once
// The parametric model family the rANS coder uses: P(z) ∝ exp(−(z/s)^α) over zigzagged residuals
// (α = 1: geometric; kShapes of them), s on a log grid, quantised to kProbBits. Built once per process, shared by every stream,
// so a stream names a model with 7 bits instead of carrying a frequency table.
#include <array>
#include <cstdint>
#include <vector>

namespace bap::bounded::impl {

inline constexpr int kProbBits = 11;
inline constexpr std::uint32_t kProbScale = 1u << kProbBits;
inline constexpr int kScales = 32;                // P(1)/P(0) on a log grid
inline constexpr int kShapes = 1;                 // tail exponents α (more shapes gained ~1%)
inline constexpr int kModels = kScales * kShapes;
inline constexpr int kMaxLowBits = 11;  // low bits sent uniformly through the same rANS state
inline constexpr int kMaxAlphabet = 254;  // symbols before the escape

struct Model {
  int alphabet = 0;  // symbols 0..alphabet-1; symbol `alphabet` is the escape
  std::vector<std::uint16_t> freq, start;  // alphabet + 1 entries
  std::vector<double> cost;                 // bits per symbol, alphabet + 1 entries
  // Decode table: slot → sym | freq << 8 | (slot − start) << 20.
  std::array<std::uint32_t, kProbScale> table;
};

const std::array<Model, kModels>& models();

inline std::uint32_t zigzag(std::int64_t v) {
  return static_cast<std::uint32_t>(v < 0 ? ((-v) << 1) - 1 : v << 1);
}
inline std::int32_t unzigzag(std::uint32_t z) {
  return static_cast<std::int32_t>((z >> 1) ^ (0u - (z & 1)));
}
inline int varint_bytes(std::uint32_t v) {
  int n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}

}  // namespace bap::bounded::impl
