#include <fmt/format.h>

#include <cstring>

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
  if (info.geometry_hash != 0 && info.geometry_hash != skeleton.geometry_hash()) {
    const std::string what = fmt::format(
        "{}'s bound was verified on another skeleton geometry (geometry hash {:016x}; {} has {:016x}): bone "
        "lengths, directions or axes differ",
        entry.name, info.geometry_hash, skeleton.source, skeleton.geometry_hash());
    if (!check || !check->retarget)
      throw InputError::at_byte(file, info.geometry_hash_at, what + "; --retarget decodes it anyway, without the bound");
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
