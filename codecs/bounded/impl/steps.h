#pragma once
// Quantiser steps as the container stores them: one float32 base for the stream and one byte per
// column, step = base · 2^(v/16). The decoder and the encoder's verification compute the same
// doubles (one IEEE multiply and an exact ldexp), so the verified reconstruction is the decoded one.
#include <bit>
#include <cmath>
#include <cstdint>

namespace bap::bounded::impl {

// 2^(j/16), j = 0..15, as exact literals (no libm in the decoder's arithmetic).
inline constexpr double kSixteenthOctave[16] = {
    1.0,
    1.0442737824274138403219664787399,
    1.0905077326652576592070106557607,
    1.1387886347566916537038302838415,
    1.1892071150027210667174999705605,
    1.2418578120734840485936774687266,
    1.2968395546510096659337541177925,
    1.3542555469368927282620671945829,
    1.4142135623730950488016887242097,
    1.4768261459394993113869076159211,
    1.5422108254079408236122918620907,
    1.6104903319492543081795206673574,
    1.6817928305074290860622509524664,
    1.7562521603732994831121606193754,
    1.8340080864093424634870831895883,
    1.9152065613971472938726112702958,
};

// × 2^(code div 16) is exact, as ldexp is, by the power of two's bits (ldexp costs a libm call).
inline double step_of(float base, std::uint8_t code) {
  return static_cast<double>(base) * kSixteenthOctave[code & 15] *
         std::bit_cast<double>(static_cast<std::uint64_t>(1023 + (code >> 4)) << 52);
}

// The value a column's integer k reconstructs to: the only float arithmetic of the decoder.
inline float value_of(std::int32_t k, double step) { return static_cast<float>(static_cast<double>(k) * step); }

// How a codec turns k into a value: bounded-rans as value_of; bounded-pack in single precision,
// float(k) · float(step) (|k| < 2^24, so float(k) is exact), one IEEE multiply as SIMD does it.
enum class Arithmetic : std::uint8_t { f64_product, f32_product };
inline float value_of(std::int32_t k, double step, Arithmetic a) {
  return a == Arithmetic::f64_product ? value_of(k, step) : static_cast<float>(k) * static_cast<float>(step);
}

}  // namespace bap::bounded::impl
