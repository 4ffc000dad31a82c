#include "codecs/bounded/impl/container.h"

#include <fmt/format.h>

#include <cmath>

#include "codecs/bounded/bounded.h"
#include "codecs/common/bytes.h"
#include "codecs/common/checksum.h"

namespace bap::bounded::impl {

std::uint32_t segment_count(std::uint32_t frames, std::uint32_t nd) {
  return nd == 0 ? 0 : static_cast<std::uint32_t>((std::uint64_t{frames} + nd - 1) / nd);
}

Encoded write_container(const Header& h, std::span<const std::byte> payload, std::size_t model_bytes) {
  ByteWriter w;
  w.put<std::uint32_t>(kMagic);
  w.put<std::uint16_t>(kVersion);
  w.put<std::uint16_t>(0);
  w.put<std::uint32_t>(h.frames);
  w.put<std::uint32_t>(h.dofs);
  w.put<double>(h.fps);
  w.put<std::uint64_t>(h.skeleton_hash);
  w.put<float>(h.max_error_cm);
  w.put<float>(h.step_base);
  w.put<std::uint32_t>(h.nd);
  w.put<std::uint32_t>(h.segments);
  w.put<std::uint32_t>(h.payload_bytes);
  for (std::uint8_t c : h.step_code) w.put<std::uint8_t>(c);
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    w.put<std::uint32_t>(h.raw_bytes[s]);
    w.put<std::uint32_t>(h.rans_bytes[s]);
  }
  const std::size_t header = w.size();
  w.put_bytes(payload);
  w.put<std::uint32_t>(checksum32(w.bytes()));
  Encoded e;
  e.codec = "bounded-rans";
  e.size.header = header;
  e.size.tables = model_bytes;
  e.size.payload = payload.size() - model_bytes;
  e.size.trailer = 4;
  e.bytes = w.take();
  return e;
}

Header parse_header(std::span<const std::byte> bytes, const std::string& file) {
  ByteReader r(bytes, file);
  Header h;
  const auto magic = r.get<std::uint32_t>("magic");
  if (magic != kMagic) r.fail_at(0, fmt::format("bad magic 0x{:08x}: not a bounded-rans stream", magic));
  const auto version = r.get<std::uint16_t>("version");
  if (version != kVersion) r.fail_at(4, fmt::format("unsupported version {} (this build reads {})", version, kVersion));
  if (r.get<std::uint16_t>("flags") != 0) r.fail_at(6, "unknown flags");
  if (bytes.size() < kFixedHeaderBytes + 4) r.fail_at(bytes.size(), "truncated: shorter than the fixed header");
  {
    std::uint32_t stored;
    std::memcpy(&stored, bytes.data() + bytes.size() - 4, 4);
    if (stored != checksum32(bytes.first(bytes.size() - 4)))
      r.fail_at(bytes.size() - 4, "checksum mismatch: the stream is corrupt or truncated");
  }
  h.frames = r.get<std::uint32_t>("frame count");
  h.dofs = r.get<std::uint32_t>("dof count");
  if (h.frames == 0 || h.frames > kMaxFrames) r.fail_at(8, fmt::format("absurd frame count {}", h.frames));
  if (h.dofs == 0 || h.dofs > kMaxDofs) r.fail_at(12, fmt::format("absurd dof count {}", h.dofs));
  if (std::uint64_t{h.frames} * h.dofs > kMaxValues)
    r.fail_at(8, fmt::format("absurd size: {} frames × {} dofs", h.frames, h.dofs));
  h.fps = r.get<double>("fps");
  if (!std::isfinite(h.fps) || h.fps <= 0 || h.fps > 1e6) r.fail_at(16, fmt::format("absurd fps {}", h.fps));
  h.skeleton_hash = r.get<std::uint64_t>("skeleton hash");
  h.max_error_cm = r.get<float>("max error");
  h.step_base = r.get<float>("step base");
  if (!std::isfinite(h.step_base) || !(h.step_base > 0) || h.step_base > 1e6f)
    r.fail_at(36, fmt::format("absurd step base {}", h.step_base));
  h.nd = r.get<std::uint32_t>("segment length");
  h.segments = r.get<std::uint32_t>("segment count");
  if (h.nd == 0 || h.segments != segment_count(h.frames, h.nd))
    r.fail_at(40, fmt::format("segment length {} and count {} do not fit {} frames", h.nd, h.segments, h.frames));
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  // Everything below is sized by dofs and segments: check it fits the file before reading it.
  const std::uint64_t tables = std::uint64_t{h.dofs} + std::uint64_t{h.segments} * 8;
  if (tables + h.payload_bytes + 4 != r.remaining())
    r.fail_at(r.pos(), fmt::format("sizes disagree with the file: {} bytes of step codes and segment sizes and {} of "
                                   "payload, but {} bytes left",
                                   tables, h.payload_bytes, r.remaining() - 4 + 4));
  const auto codes = r.get_bytes(h.dofs, "step codes");
  h.step_code.resize(h.dofs);
  std::memcpy(h.step_code.data(), codes.data(), h.dofs);
  h.raw_bytes.resize(h.segments);
  h.rans_bytes.resize(h.segments);
  h.segment_at.resize(h.segments);
  std::uint64_t at = r.pos() + std::uint64_t{h.segments} * 8, sum = 0, rans_sum = 0;
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const std::size_t where = r.pos();
    h.raw_bytes[s] = r.get<std::uint32_t>("raw stream size");
    h.rans_bytes[s] = r.get<std::uint32_t>("rANS stream size");
    const std::uint32_t rows = h.end_frame(s) - h.first_frame(s);
    // The first row is varints (≥ 1 byte a value); the rANS stream holds its states and whole words.
    if (h.raw_bytes[s] < h.dofs) r.fail_at(where, fmt::format("segment {}: raw stream of {} bytes cannot hold its first row", s, h.raw_bytes[s]));
    if (rows > 1 ? (h.rans_bytes[s] < kStateBytes || (h.rans_bytes[s] - kStateBytes) % 2 != 0) : h.rans_bytes[s] != 0)
      r.fail_at(where + 4, fmt::format("segment {}: bad rANS stream size {}", s, h.rans_bytes[s]));
    h.segment_at[s] = static_cast<std::size_t>(at + sum);
    sum += std::uint64_t{h.dofs} * 2 + h.raw_bytes[s] + h.rans_bytes[s];
    rans_sum += h.rans_bytes[s];
    if (sum > h.payload_bytes) r.fail_at(where, fmt::format("segment {} runs past the payload", s));
  }
  if (sum != h.payload_bytes) r.fail_at(r.pos(), "segment sizes do not add up to the payload");
  if (std::uint64_t{h.frames - h.segments} * h.dofs > kMaxSymbolsPerRansByte * rans_sum + (std::uint64_t{h.segments} << 18))
    r.fail_at(8, fmt::format("{} frames × {} dofs cannot be coded in {} bytes of rANS stream", h.frames, h.dofs, rans_sum));
  return h;
}

}  // namespace bap::bounded::impl
