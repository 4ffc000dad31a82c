#pragma once
// The .bra container (codecs/bounded/FORMAT.md): fixed header, step codes, segment sizes, segments
// (column models, raw varint stream, interleaved rANS stream), XXH32 trailer.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/bounded/impl/stream_head.h"
#include "codecs/codec.h"

namespace bap::bounded::impl {

inline constexpr std::uint16_t kVersion = 3;  // 3: per-bone geometry records; 2: the geometry hash
inline constexpr std::size_t kFixedHeaderBytes = 62;  // through the bone count
inline constexpr std::uint32_t kMaxFrames = 1u << 26;
inline constexpr std::uint32_t kMaxDofs = 1024;
inline constexpr std::uint64_t kMaxValues = std::uint64_t{1} << 27;
inline constexpr int kLanes = 16;                    // interleaved rANS states (two AVX2 registers)
inline constexpr std::uint32_t kRansLow = 1u << 16;  // state interval [2^16, 2^32)
inline constexpr std::size_t kStateBytes = kLanes * 4;
// rANS symbols one byte of stream can carry at most: the likeliest symbol has p ≤ 2046/2048
// (0.0014 bit), so a byte codes ≤ 5,700 of them, plus what the initial states hold.
inline constexpr std::uint64_t kMaxSymbolsPerRansByte = 6000;

// A column's model in one segment (u16): bits 0..6 model index, 8..11 low bits, 15 order-2 prediction.
struct ColumnModel {
  std::uint8_t model = 0, low_bits = 0;
  bool order2 = false;
  std::uint16_t pack() const {
    return static_cast<std::uint16_t>(model | (low_bits << 8) | (order2 ? 0x8000 : 0));
  }
};

struct Header : StreamHead {
  std::uint32_t nd = 0, segments = 0, payload_bytes = 0;
  std::vector<std::uint8_t> step_code;               // dofs
  std::vector<std::uint32_t> raw_bytes, rans_bytes;  // segments
  std::vector<std::size_t> segment_at;               // file offset of each segment, set by parse
  std::uint32_t first_frame(std::uint32_t s) const { return s * nd; }
  std::uint32_t end_frame(std::uint32_t s) const {
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(frames, std::uint64_t{s + 1} * nd));
  }
};

std::uint32_t segment_count(std::uint32_t frames, std::uint32_t nd);
// Segments hold their models, raw and rANS bytes, in that order; sizes in h.raw_bytes/rans_bytes.
Encoded write_container(const Header& h, std::span<const std::byte> payload, std::size_t model_bytes);
// Checks the checksum, every size and their sum against the file before anything is allocated.
Header parse_header(std::span<const std::byte> bytes, const std::string& file);

}  // namespace bap::bounded::impl
