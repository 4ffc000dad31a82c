#pragma once
// The container every peer codec shares (codecs/peers/FORMAT.md): a fixed header with the skeleton
// hash and units, the column kinds, an optional intra row, the library's payload, an XXH32 trailer.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"

namespace bap::peers {

inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kFixedHeaderBytes = 64;
inline constexpr std::uint32_t kMaxFrames = 1u << 26;
inline constexpr std::uint32_t kMaxDofs = 1024;
// A zero-entropy stream (a still pose) costs a coder like rANS next to nothing, so the stream length
// cannot bound every peer's output: no peer stream declares more cells than this (64 MiB of floats).
inline constexpr std::uint64_t kMaxCells = std::uint64_t{1} << 24;

struct Header {
  std::uint32_t magic = 0;
  std::uint8_t width = 0;    // bytes per stored integer (quant: 2 or 4), 8 for zfp's doubles, 0 for draco
  std::uint8_t variant = 0;  // codec-specific (quant-rans: order | layout << 1; draco: bits)
  std::uint32_t frames = 0, dofs = 0;
  double fps = 0;
  std::uint64_t skeleton_hash = 0;
  double angle_unit_rad = 1e-5;
  double translation_unit = 1e-5;
  double knob = 0;               // quant: step in units; zfp: tolerance in units; draco: unused
  std::uint32_t raw_bytes = 0;   // bytes the library must give back
  std::uint32_t payload_bytes = 0;
  std::vector<std::uint8_t> rotation;  // per column: 1 = angle, 0 = translation
  std::vector<std::int32_t> intra;     // empty or one row of units
  std::size_t payload_offset = 0;      // set by parse_header
};

// Writes the whole container and fills the size breakdown.
Encoded write_container(const std::string& codec, const Header& h, std::span<const std::byte> payload);
// Checks the magic, version, sizes, exact length and checksum before anything is allocated from
// them. `max_raw_per_payload_byte` is how many raw bytes the codec's library can produce from one
// payload byte at best (0: no bound beyond kMaxCells).
Header parse_header(std::span<const std::byte> bytes, const std::string& file, std::uint32_t magic,
                    const char* codec, bool with_intra, std::uint64_t max_raw_per_payload_byte);
StreamInfo info_of(const Header& h, const std::string& codec);
inline std::span<const std::byte> payload_of(const Header& h, std::span<const std::byte> bytes) {
  return bytes.subspan(h.payload_offset, h.payload_bytes);
}

}  // namespace bap::peers
