#pragma once
// BAP units and MPEG-4's quantizer, shared by the encoder, the closed-loop reference and the
// decoder so that all three compute bit-identical floats.
#include <cstdint>
#include <cmath>
#include <numbers>

namespace bap::mpeg4::impl {

// |units| stays below this so residuals, zigzagged, fit 32 bits and reconstructions fit int32.
inline constexpr std::int64_t kMaxAbsUnits = std::int64_t{1} << 29;

inline double to_unit_factor(bool rotation, double angle_unit_rad, double translation_unit) {
  return rotation ? (std::numbers::pi / 180.0) / angle_unit_rad : 1.0 / translation_unit;
}
inline double from_unit_factor(bool rotation, double angle_unit_rad, double translation_unit) {
  return rotation ? angle_unit_rad * (180.0 / std::numbers::pi) : translation_unit;
}
inline float from_units(std::int64_t units, double factor) {
  return static_cast<float>(static_cast<double>(units) * factor);
}

// MPEG-4: sign(x)·(|x| ≤ q/2 ? 0 : (|x| + q/2)/q) on integers; dequantized as Q·q.
inline std::int64_t quantize(std::int64_t x, std::int64_t q) {
  const std::int64_t a = x < 0 ? -x : x;
  const std::int64_t level = a <= q / 2 ? 0 : (a + q / 2) / q;
  return x < 0 ? -level : level;
}

inline std::uint32_t zigzag(std::int64_t v) {
  return static_cast<std::uint32_t>(v < 0 ? ((-v) << 1) - 1 : v << 1);
}
inline std::int64_t unzigzag(std::uint32_t z) {
  return (z & 1) ? -static_cast<std::int64_t>((z >> 1) + 1) : static_cast<std::int64_t>(z >> 1);
}

}  // namespace bap::mpeg4::impl
