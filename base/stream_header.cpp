#include "base/stream_header.h"

#include <fmt/format.h>

#include <cmath>

#include "base/checksum.h"

namespace bap::stream {

std::uint16_t read_magic_version(ByteReader& r, std::span<const std::uint32_t> magics, const std::string& codec,
                                 std::uint16_t min_version, std::uint16_t max_version) {
  const auto magic = r.get<std::uint32_t>("magic");
  bool known = false;
  for (std::uint32_t m : magics) known = known || m == magic;
  if (!known) r.fail_at(0, fmt::format("magic 0x{:08x} is not a {} stream", magic, codec));
  const auto version = r.get<std::uint16_t>("version");
  if (version < min_version || version > max_version)
    r.fail_at(4, min_version == max_version
                     ? fmt::format("unsupported {} version {} (this build reads {})", codec, version, max_version)
                     : fmt::format("unsupported {} version {} (this build reads {}..{})", codec, version, min_version,
                                   max_version));
  return version;
}

std::uint16_t read_magic_version(ByteReader& r, std::uint32_t magic, const std::string& codec, std::uint16_t version) {
  return read_magic_version(r, std::span(&magic, 1), codec, version, version);
}

void check_counts(const ByteReader& r, std::uint64_t frames, std::uint64_t dofs, const Limits& limits) {
  if (frames == 0 || frames > limits.max_frames)
    r.fail_at(8, fmt::format("absurd frame count {} (1..{})", frames, limits.max_frames));
  if (dofs == 0 || dofs > limits.max_dofs) r.fail_at(12, fmt::format("absurd dof count {} (1..{})", dofs, limits.max_dofs));
  if (limits.max_values && frames * dofs > limits.max_values)
    r.fail_at(8, fmt::format("absurd size: {} frames × {} dofs (at most {} values)", frames, dofs, limits.max_values));
}

void check_fps(const ByteReader& r, double fps, std::size_t offset) {
  if (!std::isfinite(fps) || fps <= 0 || fps > 1e6) r.fail_at(offset, fmt::format("absurd fps {}", fps));
}

void check_length(const ByteReader& r, std::uint64_t expected) {
  const std::size_t actual = r.data().size();
  if (expected != actual)
    r.fail_at(actual, fmt::format("{}: the header describes {} bytes, the stream has {}",
                                  expected > actual ? "truncated" : "unexpected trailing data", expected, actual));
}

Shape read_shape(ByteReader& r, const Limits& limits) {
  Shape s;
  const std::size_t at = r.pos();
  s.frames = r.get<std::uint32_t>("frame count");
  s.dofs = r.get<std::uint32_t>("dof count");
  check_counts(r, s.frames, s.dofs, limits);
  s.fps = r.get<double>("fps");
  check_fps(r, s.fps, at + 8);
  s.skeleton_hash = r.get<std::uint64_t>("skeleton hash");
  return s;
}

void write_prefix(ByteWriter& w, std::uint32_t magic, std::uint16_t version, std::uint8_t own6, std::uint8_t own7,
                  const Shape& s) {
  w.put<std::uint32_t>(magic);
  w.put<std::uint16_t>(version);
  w.put<std::uint8_t>(own6);
  w.put<std::uint8_t>(own7);
  w.put<std::uint32_t>(s.frames);
  w.put<std::uint32_t>(s.dofs);
  w.put<double>(s.fps);
  w.put<std::uint64_t>(s.skeleton_hash);
}

Units read_units(ByteReader& r) {
  const std::size_t at = r.pos();
  Units u;
  u.angle_rad = r.get<double>("angle unit");
  u.translation = r.get<double>("translation unit");
  for (double v : {u.angle_rad, u.translation})
    if (!std::isfinite(v) || v <= 0 || v > 1) r.fail_at(at, fmt::format("absurd unit {}", v));
  return u;
}

void write_units(ByteWriter& w, const Units& u) {
  w.put<double>(u.angle_rad);
  w.put<double>(u.translation);
}

bool trailer_matches(std::span<const std::byte> bytes, std::uint32_t computed) {
  return bytes.size() >= kTrailerBytes && load_le<std::uint32_t>(bytes.data() + bytes.size() - kTrailerBytes) == computed;
}

void check_trailer(std::span<const std::byte> bytes, std::uint32_t computed, const std::string& file) {
  if (trailer_matches(bytes, computed)) return;
  const std::size_t at = bytes.size() < kTrailerBytes ? 0 : bytes.size() - kTrailerBytes;
  const std::uint32_t stored = bytes.size() < kTrailerBytes ? 0 : load_le<std::uint32_t>(bytes.data() + at);
  throw InputError::at_byte(file, at,
                            fmt::format("checksum mismatch (stored 0x{:08x}, computed 0x{:08x}): the stream is "
                                        "corrupt or truncated",
                                        stored, computed));
}

void check_trailer_xxh32(std::span<const std::byte> bytes, const std::string& file) {
  check_trailer(bytes, checksum32(bytes.first(bytes.size() < kTrailerBytes ? 0 : bytes.size() - kTrailerBytes)), file);
}

}  // namespace bap::stream
