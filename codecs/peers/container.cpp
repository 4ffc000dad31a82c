#include "codecs/peers/container.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "codecs/common/bytes.h"
#include "codecs/common/checksum.h"

namespace bap::peers {

Encoded write_container(const std::string& codec, const Header& h, std::span<const std::byte> payload) {
  ByteWriter w;
  w.put<std::uint32_t>(h.magic);
  w.put<std::uint16_t>(kVersion);
  w.put<std::uint8_t>(h.width);
  w.put<std::uint8_t>(h.variant);
  w.put<std::uint32_t>(h.frames);
  w.put<std::uint32_t>(h.dofs);
  w.put<double>(h.fps);
  w.put<std::uint64_t>(h.skeleton_hash);
  w.put<double>(h.angle_unit_rad);
  w.put<double>(h.translation_unit);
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
  h.magic = r.get<std::uint32_t>("magic");
  if (h.magic != magic) r.fail_at(0, fmt::format("bad magic 0x{:08x}: not a {} stream", h.magic, codec));
  const auto version = r.get<std::uint16_t>("version");
  if (version != kVersion) r.fail_at(4, fmt::format("unsupported version {} (this build reads {})", version, kVersion));
  h.width = r.get<std::uint8_t>("sample width");
  h.variant = r.get<std::uint8_t>("variant");
  h.frames = r.get<std::uint32_t>("frame count");
  h.dofs = r.get<std::uint32_t>("dof count");
  if (h.frames == 0 || h.frames > kMaxFrames) r.fail_at(8, fmt::format("absurd frame count {}", h.frames));
  if (h.dofs == 0 || h.dofs > kMaxDofs) r.fail_at(12, fmt::format("absurd dof count {}", h.dofs));
  if (std::uint64_t{h.frames} * h.dofs > kMaxCells)
    r.fail_at(8, fmt::format("absurd size: {} frames × {} dofs (at most {} values)", h.frames, h.dofs, kMaxCells));
  h.fps = r.get<double>("fps");
  if (!std::isfinite(h.fps) || h.fps <= 0 || h.fps > 1e6) r.fail_at(16, fmt::format("absurd fps {}", h.fps));
  h.skeleton_hash = r.get<std::uint64_t>("skeleton hash");
  h.angle_unit_rad = r.get<double>("angle unit");
  h.translation_unit = r.get<double>("translation unit");
  for (double u : {h.angle_unit_rad, h.translation_unit})
    if (!std::isfinite(u) || u <= 0 || u > 1) r.fail_at(32, fmt::format("absurd unit {}", u));
  h.knob = r.get<double>("knob");
  if (!std::isfinite(h.knob) || h.knob < 0 || h.knob > 1e9) r.fail_at(48, fmt::format("absurd parameter {}", h.knob));
  h.raw_bytes = r.get<std::uint32_t>("raw size");
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  const std::uint64_t intra_bytes = with_intra ? std::uint64_t{4} * h.dofs : 0;
  const std::uint64_t expected = kFixedHeaderBytes + h.dofs + intra_bytes + h.payload_bytes + 4;
  if (expected != bytes.size())
    r.fail_at(bytes.size(), fmt::format("{}: the header describes {} bytes, the stream has {}",
                                        expected > bytes.size() ? "truncated" : "unexpected trailing data", expected,
                                        bytes.size()));
  if (max_raw_per_payload_byte &&
      std::uint64_t{h.raw_bytes} > max_raw_per_payload_byte * h.payload_bytes + 64)
    r.fail_at(56, fmt::format("{} raw bytes cannot come from {} payload bytes of {}", h.raw_bytes, h.payload_bytes,
                              codec));
  const auto body = bytes.first(bytes.size() - 4);
  std::uint32_t stored;
  std::memcpy(&stored, bytes.data() + body.size(), 4);
  if (checksum32(body) != stored)
    r.fail_at(body.size(), fmt::format("checksum mismatch (stored 0x{:08x}, computed 0x{:08x}): corrupt stream", stored,
                                       checksum32(body)));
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
