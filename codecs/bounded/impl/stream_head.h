#pragma once
// The first 48 bytes both bounded containers (.bra, .bpk) share: magic,
// version, flags (0), frames, dofs, fps, skeleton hash, the max error met, the
// step base and the geometry hash (codecs/bounded/FORMAT.md).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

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
  // The per-bone records (FORMAT.md): written from `geometry`; a parse sets only the count and offset,
  // and stream_info reads them (read_geometry), so a decode copies none.
  std::vector<BoneGeometry> geometry{};
  std::uint32_t bones = 0;
  std::size_t bones_at = 0;
};

// The geometry hash's offset, for errors that name it.
inline constexpr std::size_t kGeometryHashAt = 40;
// Both containers: the u16 bone count at 60, ending the fixed header, then a 6-byte record a bone
// (f32 length, u16 fingerprint) before the tables.
inline constexpr std::size_t kBoneCountAt = 60;
inline constexpr std::size_t kBoneRecordBytes = 6;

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
// The bone count and records: written after the codec's fixed fields.
void write_geometry(ByteWriter &w, const StreamHead &h);
// Reads the bone count at kBoneCountAt into h, and checks that its records
// fit `room`, the bytes the stream has for them (before the tables are sized).
void read_bone_count(ByteReader &r, StreamHead &h, std::uint64_t room);
// Skips the records read_bone_count sized.
void skip_geometry(ByteReader &r, const StreamHead &h);
// StreamInfo from a parsed head (both bounded codecs' heads are this one):
// sizes, rate, hashes and the bone records.
StreamInfo stream_info_of(const std::string &codec, std::span<const std::byte> bytes,
                          const StreamHead &h);

} // namespace bap::bounded::impl
