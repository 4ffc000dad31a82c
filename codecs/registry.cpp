#include <fmt/format.h>

#include <cstring>
#include <utility>

#include "codecs/codec.h"
#include "base/checksum.h"
#include "base/error.h"

#include "codec_entries.inc"  // generated from codecs/CMakeLists.txt's bap_codec() lines

namespace bap {

const std::vector<CodecEntry>& codec_registry() {
  static const std::vector<CodecEntry> entries = registered_entries();
  return entries;
}

const CodecEntry& find_codec(const std::string& name) {
  std::string known;
  for (const auto& e : codec_registry()) {
    if (e.name == name) return e;
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw UsageError(fmt::format("unknown codec '{}' (known: {})", name, known));
}

std::uint32_t container_checksum(std::span<const std::byte> body) {
  if (body.size() >= 4) {
    std::uint32_t magic;
    std::memcpy(&magic, body.data(), 4);
    for (const auto& e : codec_registry())
      if (e.magic == magic && e.trailer_checksum) return e.trailer_checksum(body);
  }
  return checksum32(body);
}

const CodecEntry& codec_for_stream(std::span<const std::byte> bytes, const std::string& file) {
  if (bytes.size() < 4) throw InputError::at_byte(file, 0, "too short to hold a codec's magic number");
  std::uint32_t magic;
  std::memcpy(&magic, bytes.data(), 4);
  for (const auto& e : codec_registry())
    if (e.magic == magic) return e;
  throw InputError::at_byte(file, 0, fmt::format("unknown magic 0x{:08x}: not a bapbench stream", magic));
}

namespace {
// Two lengths as text that differs where the floats do: 6 digits, or the shortest round trip.
std::pair<std::string, std::string> two_lengths(float a, float b) {
  std::string x = fmt::format("{:.6g}", a), y = fmt::format("{:.6g}", b);
  if (x == y && a != b) x = fmt::format("{}", a), y = fmt::format("{}", b);
  return {x, y};
}

// What differs between the geometry a stream's bound was verified on and `skeleton`'s, and the byte
// offset to name: the first bone whose record differs, else what only the whole-geometry hash covers.
std::string geometry_difference(const StreamInfo& info, const Skeleton& skeleton, std::size_t& at) {
  if (info.bone_record_bytes == 0) {  // a codec without per-bone records
    at = info.geometry_hash_at;
    return "bone lengths, directions or axes differ";
  }
  if (info.bones.size() != skeleton.bones.size()) {  // End Sites (the layout hash leaves them out)
    at = info.bones_at - 2;
    return fmt::format("the stream's skeleton has {} bones (End Sites included), {} has {}", info.bones.size(),
                       skeleton.source, skeleton.bones.size());
  }
  const std::vector<BoneGeometry> mine = skeleton.bone_geometry();
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (info.bones[i] == mine[i]) continue;
    at = info.bones_at + info.bone_record_bytes * i;
    const std::string& bone = skeleton.bones[i].name;
    if (info.bones[i].length != mine[i].length) {
      const auto [theirs, ours] = two_lengths(info.bones[i].length, mine[i].length);
      return fmt::format("bone {} has length {} in the stream, {} in {}", bone, theirs, ours, skeleton.source);
    }
    // Equal to float precision; the fingerprint hashes the rest (and the exact length).
    return fmt::format("bone {}'s direction, axis or axis order differ (length {:.6g} in both)", bone, mine[i].length);
  }
  // Every bone agrees (or its 16-bit fingerprint collides): what the whole-geometry hash adds.
  at = info.geometry_hash_at;
  return "the length unit, root order or rest pose differ";
}
}  // namespace

Motion decode_motion(std::span<const std::byte> bytes, const std::string& file, const Skeleton& skeleton,
                     const LevelMap& levels, const CodecOptions& options, DecodeCheck* check) {
  const auto& entry = codec_for_stream(bytes, file);
  auto codec = entry.create(options);
  StreamInfo info = codec->stream_info(bytes, file);
  if (info.skeleton_hash != skeleton.layout_hash())
    throw InputError::at_byte(file, 0,
                              fmt::format("stream was encoded for another skeleton layout (hash {:016x}, {} has {:016x})",
                                          info.skeleton_hash, skeleton.source, skeleton.layout_hash()));
  if (static_cast<std::size_t>(info.dofs) != skeleton.dof_count())
    throw InputError::at_byte(file, 0, fmt::format("stream has {} dofs, skeleton {} has {}", info.dofs,
                                                   skeleton.source, skeleton.dof_count()));
  // The 64-bit hash decides; the per-bone records only say where the geometries part.
  if (info.geometry_hash != 0 && info.geometry_hash != skeleton.geometry_hash()) {
    std::size_t at = info.geometry_hash_at;
    const std::string what = fmt::format("{}'s bound was verified on another skeleton geometry: {}", entry.name,
                                         geometry_difference(info, skeleton, at));
    if (!check || !check->retarget)
      throw InputError::at_byte(file, at, what + "; --retarget decodes it anyway, without the bound");
    check->warning = what + "; decoded with --retarget: the max-error bound no longer applies";
  }
  Motion m;
  m.skeleton = skeleton;
  m.columns = make_columns(skeleton, levels);
  m.fps = info.fps;
  m.source = file;
  m.X.resize(info.frames, info.dofs);
  codec->decode(bytes, m.X, file);
  return m;
}

}  // namespace bap
