#pragma once
// The first 48 bytes both bounded containers (.bra, .bpk) share: magic,
// version, flags (0), frames, dofs, fps, skeleton hash, the max error met, the
// step base and the geometry hash (codecs/bounded/FORMAT.md).
#include <cstdint>
#include <span>
#include <string>

#include "codecs/codec.h"
#include "base/bytes.h"
#include "codecs/motion/motion.h"

namespace bap::bounded::impl {

struct StreamHead {
  std::uint32_t frames = 0, dofs = 0;
  double fps = 0;
  std::uint64_t skeleton_hash = 0;
  float max_error_cm = 0; // the bound the encoder met (informational)
  float step_base = 0;
  // Skeleton::geometry_hash() of the skeleton the bound was verified on: the guarantee holds on it alone.
  std::uint64_t geometry_hash = 0;
};

// The geometry hash's offset, for errors that name it.
inline constexpr std::size_t kGeometryHashAt = 40;

struct HeadFormat {
  std::uint32_t magic;
  std::uint16_t version;
  const char *codec; // "bounded-rans", for "not a bounded-rans stream"
  std::uint32_t max_frames, max_dofs;
  std::uint64_t max_values;
  std::size_t min_bytes; // the fixed header and the trailer
  std::uint32_t (*checksum)(
      std::span<const std::byte>); // of every byte before the trailer
};

StreamHead head_of(const Motion &m, double max_error_cm, float step_base);
void write_head(ByteWriter &w, const HeadFormat &f, const StreamHead &h);
// Appends the payload and the XXH32 trailer; the sizes: header (what w held),
// tables (the payload's first table_bytes), payload, trailer.
Encoded seal(ByteWriter &w, const HeadFormat &f,
             std::span<const std::byte> payload, std::size_t table_bytes);
// Reads and checks the head, and the stream's XXH32 trailer, from the start of
// `bytes`.
StreamHead read_head(ByteReader &r, std::span<const std::byte> bytes,
                     const HeadFormat &f);

} // namespace bap::bounded::impl
