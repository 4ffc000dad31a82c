#include "codecs/peers/container.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "base/bytes.h"
#include "base/checksum.h"
#include "base/stream_header.h"

namespace bap::peers {

Encoded write_container(const std::string& codec, const Header& h, std::span<const std::byte> payload) {
  ByteWriter w;
  stream::write_prefix(w, h.magic, kVersion, h.width, h.variant, {h.frames, h.dofs, h.fps, h.skeleton_hash});
  stream::write_units(w, {h.angle_unit_rad, h.translation_unit});
  w.put<double>(h.knob);
  w.put<std::uint32_t>(h.raw_bytes);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(payload.size()));
  for (std::uint8_t r : h.rotation) w.put<std::uint8_t>(r);
  for (std::int32_t v : h.intra) w.put<std::int32_t>(v);
  const std::size_t header_bytes = w.size();
  w.put_bytes(payload);
  w.put<std::uint32_t>(checksum32(w.bytes()));
  Encoded e;
  e.codec = codec;
  e.size.header = header_bytes;
  e.size.payload = payload.size();
  e.size.trailer = 4;
  e.bytes = w.take();
  return e;
}

Header parse_header(std::span<const std::byte> bytes, const std::string& file, std::uint32_t magic, const char* codec,
                    bool with_intra, std::uint64_t max_raw_per_payload_byte) {
  ByteReader r(bytes, file);
  Header h;
  stream::read_magic_version(r, magic, codec, kVersion);
  h.magic = magic;
  h.width = r.get<std::uint8_t>("sample width");
  h.variant = r.get<std::uint8_t>("variant");
  stream::read_shape_and_units(r, {kMaxFrames, kMaxDofs, kMaxCells}, h);
  h.knob = r.get<double>("knob");
  if (!std::isfinite(h.knob) || h.knob < 0 || h.knob > 1e9) r.fail_at(48, fmt::format("absurd parameter {}", h.knob));
  h.raw_bytes = r.get<std::uint32_t>("raw size");
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  const std::uint64_t intra_bytes = with_intra ? std::uint64_t{4} * h.dofs : 0;
  const std::uint64_t expected = kFixedHeaderBytes + h.dofs + intra_bytes + h.payload_bytes + 4;
  stream::check_length(r, expected);
  if (max_raw_per_payload_byte &&
      std::uint64_t{h.raw_bytes} > max_raw_per_payload_byte * h.payload_bytes + 64)
    r.fail_at(56, fmt::format("{} raw bytes cannot come from {} payload bytes of {}", h.raw_bytes, h.payload_bytes,
                              codec));
  stream::check_trailer_xxh32(bytes, file);
  h.rotation.resize(h.dofs);
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    h.rotation[c] = r.get<std::uint8_t>("column kind");
    if (h.rotation[c] > 1) r.fail_at(r.pos() - 1, fmt::format("column {}: bad kind {}", c, h.rotation[c]));
  }
  if (with_intra) {
    h.intra.resize(h.dofs);
    for (std::uint32_t c = 0; c < h.dofs; ++c) h.intra[c] = r.get<std::int32_t>("intra row");
  }
  h.payload_offset = r.pos();
  return h;
}

StreamInfo info_of(const Header& h, const std::string& codec) {
  StreamInfo s;
  s.codec = codec;
  s.frames = h.frames;
  s.dofs = h.dofs;
  s.fps = h.fps;
  s.skeleton_hash = h.skeleton_hash;
  return s;
}

}  // namespace bap::peers
