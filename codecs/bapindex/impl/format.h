#pragma once
// Byte layout of the .bai header and segment word (FORMAT.md).
#include <cstdint>

namespace bap::bapindex::impl {

// Header flags (u16 at offset 6); any other bit set is rejected.
inline constexpr std::uint16_t kFlagPack = 1u << 0;
inline constexpr std::uint16_t kFlagClosedLoop = 1u << 1;
inline constexpr std::uint16_t kFlagUnwrap = 1u << 2;
inline constexpr std::uint16_t kFlagColumnOrder = 1u << 3;  // version 2: m × u16 column order after I
inline constexpr std::uint16_t kKnownFlagsV1 = kFlagPack | kFlagClosedLoop | kFlagUnwrap;
inline constexpr std::uint16_t kKnownFlags = kKnownFlagsV1 | kFlagColumnOrder;

// The c1 word of a segment: rows in bits 0..23, b in bits 24..31.
inline constexpr std::uint32_t segment_word(std::uint32_t rows, int bits) {
  return rows | (static_cast<std::uint32_t>(bits) << 24);
}
inline constexpr std::uint32_t kMaxSegmentRows = (1u << 24) - 1;

}  // namespace bap::bapindex::impl
