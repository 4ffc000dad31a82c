#pragma once
// The .bpk container (codecs/bounded_pack/FORMAT.md): fixed header, column
// table, block offsets, blocks (the width row, the first row, the residual
// rows), XXH3 trailer.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "base/bytes.h"
#include "codecs/bounded/impl/stream_head.h"
#include "codecs/codec.h"

namespace bap::bounded_pack::impl {

inline constexpr std::uint16_t kVersion =
    4; // 4: per-bone geometry records; 3: packed width rows; 2: the geometry hash
inline constexpr std::size_t kFixedHeaderBytes = 62; // through the bone count
inline constexpr std::size_t kColumnBytes = 8;
inline constexpr std::uint32_t kMaxFrames = 1u << 26;
inline constexpr std::uint32_t kMaxDofs = 1024;
inline constexpr std::uint64_t kMaxValues = std::uint64_t{1} << 27;
inline constexpr std::uint32_t kMaxBlock = 64;
inline constexpr int kMaxWidth =
    24; // bits of a packed value: with its bit shift (≤ 7) it fits a u32 load
inline constexpr int kMaxWidthBits = 4; // bits of a block's width field
// Steps round down by < 2^(1/16), so |k| stays below 2^21: first rows fit 22
// bits, order-2 residuals 24.
inline constexpr double kMaxAbsK = (1 << 21) / 1.1;
// Column flags: bit 0 order-2 prediction, bits 1-3 the bits of a block's width
// excess over the floor, bit 4 a bias bit below it in every width field.
inline constexpr std::uint8_t kOrder2 = 1;
inline constexpr int kWidthBitsShift = 1;
inline constexpr std::uint8_t kBiasBit = 16;
inline constexpr std::uint8_t kKnownFlags = kOrder2 | (7u << kWidthBitsShift) | kBiasBit;

struct Column {
  std::uint8_t step_code = 0, flags = 0, base_width = 0, width_floor = 0;
  std::int32_t kmin = 0;
  std::uint32_t excess_bits() const { return (flags >> kWidthBitsShift) & 7u; }
  std::uint32_t bias_bit() const { return (flags & kBiasBit) ? 1u : 0u; }
  // A block's width field: the excess, then (bias_bit) the bias bit below it.
  std::uint32_t width_bits() const { return excess_bits() + bias_bit(); }
};

struct Header : bounded::impl::StreamHead {
  std::uint32_t block = 0, blocks = 0, payload_bytes = 0;
  std::vector<Column> column;
  std::vector<std::uint32_t> block_at; // payload offset of each block
  std::size_t payload_at = 0;          // file offset of the payload
  std::uint32_t first_frame(std::uint32_t b) const { return b * block; }
  std::uint32_t rows(std::uint32_t b) const {
    return static_cast<std::uint32_t>(
               std::min<std::uint64_t>(frames, std::uint64_t{b + 1} * block)) -
           b * block;
  }
  // Σ over the columns of a per-column width, in whole bytes.
  std::uint32_t width_row_bytes() const; // Σ width_bits
  std::uint32_t base_row_bytes() const;  // Σ base_width
};

std::uint32_t block_count(std::uint32_t frames, std::uint32_t block);

Encoded write_container(const Header &h, std::span<const std::byte> payload,
                        std::size_t width_bytes);
// Checks the checksum, the column table, every block's size against its
// offsets, before anything is allocated beyond what the file's own size
// bounds.
Header parse_header(std::span<const std::byte> bytes, const std::string &file);

// The field of `width` bits at bit `bit` of `row` (FORMAT.md: one u32 load).
inline std::uint32_t field(const std::byte *row, std::uint32_t bit,
                           std::uint32_t width) {
  return (load_le<std::uint32_t>(row + (bit >> 3)) >> (bit & 7)) &
         ((1u << width) - 1);
}

} // namespace bap::bounded_pack::impl
