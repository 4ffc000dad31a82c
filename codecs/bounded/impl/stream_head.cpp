#include "codecs/bounded/impl/stream_head.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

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
  return h;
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
  StreamHead h{shape.frames, shape.dofs, shape.fps, shape.skeleton_hash, 0, 0};
  h.max_error_cm = r.get<float>("max error");
  h.step_base = r.get<float>("step base");
  if (!std::isfinite(h.step_base) || !(h.step_base > 0) || h.step_base > 1e6f)
    r.fail_at(36, fmt::format("absurd step base {}", h.step_base));
  h.geometry_hash = r.get<std::uint64_t>("geometry hash");
  return h;
}

} // namespace bap::bounded::impl
