#pragma once
// What every bapbench container shares (each codec's FORMAT.md): a u32 magic at byte 0 and a u16
// version at byte 4, a frame count at 8 and a dof count at 12 checked against limits before anything
// is sized from them, an exact length, and a 4-byte checksum trailer over every byte before it.
// Each codec reads its own fields between them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "base/bytes.h"

namespace bap::stream {

inline constexpr std::size_t kTrailerBytes = 4;

struct Limits {
  std::uint64_t max_frames = 0, max_dofs = 0;
  std::uint64_t max_values = 0;  // frames × dofs; 0: no limit beyond the two
};

// Reads the magic (one of `magics`, else "magic 0x… is not a <codec> stream") and the version (in
// min_version..max_version, else "unsupported version …"). Returns the version; r is left at byte 6.
std::uint16_t read_magic_version(ByteReader& r, std::span<const std::uint32_t> magics, const std::string& codec,
                                 std::uint16_t min_version, std::uint16_t max_version);
std::uint16_t read_magic_version(ByteReader& r, std::uint32_t magic, const std::string& codec, std::uint16_t version);

// The frame (byte 8) and dof (byte 12) counts, already read, against the limits: "absurd frame count …".
void check_counts(const ByteReader& r, std::uint64_t frames, std::uint64_t dofs, const Limits& limits);
// A positive, finite frame rate of at most 1e6, read at `offset`.
void check_fps(const ByteReader& r, double fps, std::size_t offset);
// The header's length against the stream's: "truncated" or "unexpected trailing data", at the end.
void check_length(const ByteReader& r, std::uint64_t expected);

// Bytes 8..31 of mpeg4's, bounded-rans' and the peers' containers: frame and dof counts (checked
// against the limits), the frame rate (checked) and the skeleton layout hash.
struct Shape {
  std::uint32_t frames = 0, dofs = 0;
  double fps = 0;
  std::uint64_t skeleton_hash = 0;
};
Shape read_shape(ByteReader& r, const Limits& limits);
// Bytes 0..31: magic, version, two bytes of the codec's own, then the shape.
void write_prefix(ByteWriter& w, std::uint32_t magic, std::uint16_t version, std::uint8_t own6, std::uint8_t own7,
                  const Shape& s);
// The integer units of angles (radians) and translations (length units), each in (0, 1].
struct Units {
  double angle_rad = 1e-5, translation = 1e-5;
};
Units read_units(ByteReader& r);
void write_units(ByteWriter& w, const Units& u);
// The shape (at byte 8), then the units, into a header with those fields (mpeg4's and the peers').
template <class Header>
void read_shape_and_units(ByteReader& r, const Limits& limits, Header& h) {
  const Shape s = read_shape(r, limits);
  h.frames = s.frames;
  h.dofs = s.dofs;
  h.fps = s.fps;
  h.skeleton_hash = s.skeleton_hash;
  const Units u = read_units(r);
  h.angle_unit_rad = u.angle_rad;
  h.translation_unit = u.translation;
}

// The trailer: true when the last 4 bytes equal `computed` (the checksum of the bytes before them).
bool trailer_matches(std::span<const std::byte> bytes, std::uint32_t computed);
// InputError at the trailer's offset when it does not match: one message for every codec.
void check_trailer(std::span<const std::byte> bytes, std::uint32_t computed, const std::string& file);
// check_trailer with XXH32 (base/checksum.h), the checksum of every container but BAP-Indexing v2's.
void check_trailer_xxh32(std::span<const std::byte> bytes, const std::string& file);

}  // namespace bap::stream
