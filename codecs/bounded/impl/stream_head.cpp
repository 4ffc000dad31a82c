#include "codecs/bounded/impl/stream_head.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "base/error.h"
#include "base/stream_header.h"

namespace bap::bounded::impl {

StreamHead head_of(const Motion &m, double max_error_cm, float step_base) {
  StreamHead h;
  h.frames = static_cast<std::uint32_t>(m.frames());
  h.dofs = static_cast<std::uint32_t>(m.dofs());
  h.fps = m.fps;
  h.skeleton_hash = m.skeleton.layout_hash();
  h.max_error_cm = static_cast<float>(max_error_cm);
  h.step_base = step_base;
  h.geometry_hash = m.skeleton.geometry_hash();
  h.geometry = m.skeleton.bone_geometry();
  return h;
}

void write_geometry(ByteWriter &w, const StreamHead &h) {
  if (h.geometry.empty() || h.geometry.size() > 0xFFFF)
    throw UsageError(fmt::format("a bounded stream carries 1..65535 bones, not {}", h.geometry.size()));
  w.put<std::uint16_t>(static_cast<std::uint16_t>(h.geometry.size()));
  for (const BoneGeometry &b : h.geometry) {
    w.put<float>(b.length);
    w.put<std::uint16_t>(b.fingerprint);
  }
}

void read_bone_count(ByteReader &r, StreamHead &h, std::uint64_t room) {
  h.bones = r.get<std::uint16_t>("bone count");
  // A skeleton has its root at least; the records must fit what the file holds.
  if (h.bones == 0)
    r.fail_at(kBoneCountAt, "bone count 0: a skeleton has at least its root");
  if (std::uint64_t{h.bones} * kBoneRecordBytes > room)
    r.fail_at(kBoneCountAt,
              fmt::format("bone count {}: its {} bytes of bone records do not fit the {} bytes the stream has "
                          "for them",
                          h.bones, std::uint64_t{h.bones} * kBoneRecordBytes, room));
  h.bones_at = r.pos();
}

void skip_geometry(ByteReader &r, const StreamHead &h) {
  (void)r.get_bytes(std::size_t{h.bones} * kBoneRecordBytes, "bone records");
}

StreamInfo stream_info_of(const std::string &codec, std::span<const std::byte> bytes,
                          const StreamHead &h) {
  StreamInfo info;
  info.codec = codec;
  info.frames = h.frames;
  info.dofs = h.dofs;
  info.fps = h.fps;
  info.skeleton_hash = h.skeleton_hash;
  info.geometry_hash = h.geometry_hash;
  info.geometry_hash_at = kGeometryHashAt;
  info.bones.resize(h.bones);  // parse checked they lie inside `bytes`
  for (std::uint32_t i = 0; i < h.bones; ++i) {
    const std::byte *rec = bytes.data() + h.bones_at + kBoneRecordBytes * i;
    info.bones[i] = {load_le<float>(rec), load_le<std::uint16_t>(rec + 4)};
  }
  info.bones_at = h.bones_at;
  info.bone_record_bytes = kBoneRecordBytes;
  return info;
}

void write_head(ByteWriter &w, const HeadFormat &f, const StreamHead &h) {
  stream::write_prefix(w, f.magic, f.version, 0, 0, {h.frames, h.dofs, h.fps, h.skeleton_hash});
  w.put<float>(h.max_error_cm);
  w.put<float>(h.step_base);
  w.put<std::uint64_t>(h.geometry_hash);
}

Encoded seal(ByteWriter &w, const HeadFormat &f,
             std::span<const std::byte> payload, std::size_t table_bytes) {
  Encoded e;
  e.codec = f.codec;
  e.size.header = w.size();
  e.size.tables = table_bytes;
  e.size.payload = payload.size() - table_bytes;
  e.size.trailer = 4;
  w.put_bytes(payload);
  w.put<std::uint32_t>(f.checksum(w.bytes()));
  e.bytes = w.take();
  return e;
}

StreamHead read_head(ByteReader &r, std::span<const std::byte> bytes,
                     const HeadFormat &f) {
  stream::read_magic_version(r, f.magic, f.codec, f.version);
  if (r.get<std::uint16_t>("flags") != 0)
    r.fail_at(6, "unknown flags");
  if (bytes.size() < f.min_bytes)
    r.fail_at(bytes.size(), "truncated: shorter than the fixed header");
  stream::check_trailer(bytes, f.checksum(bytes.first(bytes.size() - stream::kTrailerBytes)), r.file());
  const stream::Shape shape = stream::read_shape(r, {f.max_frames, f.max_dofs, f.max_values});
  StreamHead h;
  h.frames = shape.frames;
  h.dofs = shape.dofs;
  h.fps = shape.fps;
  h.skeleton_hash = shape.skeleton_hash;
  h.max_error_cm = r.get<float>("max error");
  h.step_base = r.get<float>("step base");
  if (!std::isfinite(h.step_base) || !(h.step_base > 0) || h.step_base > 1e6f)
    r.fail_at(36, fmt::format("absurd step base {}", h.step_base));
  h.geometry_hash = r.get<std::uint64_t>("geometry hash");
  return h;
}

} // namespace bap::bounded::impl
