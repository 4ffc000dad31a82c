#pragma once
// The .m4b / .m4f container (codecs/mpeg4/FORMAT.md): header, column layout, model ranges, segment
// offsets, intra rows, payload, XXH32 trailer.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4::impl {

inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kFixedHeaderBytes = 60;
inline constexpr std::size_t kLayoutBytesPerColumn = 5;  // u8 rotation, u32 step
inline constexpr std::size_t kRangeBytesPerColumn = 6;   // i32 min, u16 size
inline constexpr std::uint32_t kMaxFrames = 1u << 26;
inline constexpr std::uint32_t kMaxDofs = 1024;
inline constexpr std::uint64_t kMaxValues = std::uint64_t{1} << 27;
inline constexpr double kMinRangeBitsPerSymbol = 8.8e-5;  // just under log2(16383/16382)

struct Header {
  Backend backend = Backend::fba;
  std::uint32_t frames = 0, dofs = 0;
  double fps = 0;
  std::uint64_t skeleton_hash = 0;
  double angle_unit_rad = kAngleUnitRad;
  double translation_unit = 1e-5;
  std::uint32_t iframe_interval = 0;  // 0 = only the first frame
  std::uint32_t segments = 1;
  std::uint32_t payload_bytes = 0;
  std::vector<std::uint8_t> rotation;
  std::vector<std::int32_t> step, range_min;
  std::vector<std::uint16_t> range_size;
  std::vector<std::uint32_t> segment_offset;  // into the payload; segments entries
  // Offsets into the file, set by parse_header.
  std::size_t intra_offset = 0, payload_offset = 0;

  std::uint32_t segment_first_frame(std::uint32_t s) const { return iframe_interval ? s * iframe_interval : 0; }
  std::uint32_t segment_end_frame(std::uint32_t s) const {
    return iframe_interval ? std::min<std::uint64_t>(frames, std::uint64_t{s + 1} * iframe_interval) : frames;
  }
  std::uint32_t segment_bytes(std::uint32_t s) const {
    return (s + 1 < segments ? segment_offset[s + 1] : payload_bytes) - segment_offset[s];
  }
};

inline std::uint32_t magic_of(Backend b) { return b == Backend::fba ? kMagicFba : kMagicRange; }
inline const char* codec_name_of(Backend b) { return b == Backend::fba ? "mpeg4" : "mpeg4-fast"; }
std::uint32_t segment_count(std::uint32_t frames, std::uint32_t iframe_interval);

// Writes everything but the payload's bytes (given) and fills the size breakdown.
Encoded write_container(const Header& h, std::span<const std::int32_t> intra_rows, std::span<const std::byte> payload);
// Validates sizes, the checksum and every field before anything is allocated from them.
Header parse_header(std::span<const std::byte> bytes, const std::string& file);

}  // namespace bap::mpeg4::impl
