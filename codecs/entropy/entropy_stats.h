#pragma once
// Code-length yardsticks for symbol streams.
#include <cstdint>
#include <span>

namespace bap {

// Order-0 (static, memoryless) code length of the values: Σ count·log2(N / count), in bits.
double order0_bits(std::span<const std::int32_t> values);

}  // namespace bap
