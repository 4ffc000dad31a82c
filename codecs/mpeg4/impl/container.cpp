#include "codecs/mpeg4/impl/container.h"

#include <fmt/format.h>

#include <cmath>

#include "codecs/common/bytes.h"
#include "codecs/common/checksum.h"
#include "codecs/mpeg4/impl/alphabet.h"

namespace bap::mpeg4::impl {

std::uint32_t segment_count(std::uint32_t frames, std::uint32_t iframe_interval) {
  if (iframe_interval == 0 || frames == 0) return 1;
  return static_cast<std::uint32_t>((std::uint64_t{frames} + iframe_interval - 1) / iframe_interval);
}

Encoded write_container(const Header& h, std::span<const std::int32_t> intra_rows, std::span<const std::byte> payload) {
  ByteWriter w;
  w.put<std::uint32_t>(magic_of(h.backend));
  w.put<std::uint16_t>(kVersion);
  w.put<std::uint8_t>(static_cast<std::uint8_t>(h.backend));
  w.put<std::uint8_t>(0);
  w.put<std::uint32_t>(h.frames);
  w.put<std::uint32_t>(h.dofs);
  w.put<double>(h.fps);
  w.put<std::uint64_t>(h.skeleton_hash);
  w.put<double>(h.angle_unit_rad);
  w.put<double>(h.translation_unit);
  w.put<std::uint32_t>(h.iframe_interval);
  w.put<std::uint32_t>(h.segments);
  w.put<std::uint32_t>(h.payload_bytes);
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    w.put<std::uint8_t>(h.rotation[c]);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(h.step[c]));
  }
  const std::size_t layout_end = w.size();
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    w.put<std::int32_t>(h.range_min[c]);
    w.put<std::uint16_t>(h.range_size[c]);
  }
  const std::size_t tables_end = w.size();
  for (std::uint32_t off : h.segment_offset) w.put<std::uint32_t>(off);
  for (std::int32_t v : intra_rows) w.put<std::int32_t>(v);
  const std::size_t header_rest = w.size() - tables_end;
  w.put_bytes(payload);
  w.put<std::uint32_t>(checksum32(w.bytes()));

  Encoded e;
  e.codec = codec_name_of(h.backend);
  e.size.header = layout_end + header_rest;  // fixed header, column layout and steps, offsets, I rows
  e.size.tables = tables_end - layout_end;   // model ranges
  e.size.payload = payload.size();
  e.size.trailer = 4;
  e.bytes = w.take();
  return e;
}

Header parse_header(std::span<const std::byte> bytes, const std::string& file) {
  ByteReader r(bytes, file);
  Header h;
  const auto magic = r.get<std::uint32_t>("magic");
  if (magic != kMagicFba && magic != kMagicRange)
    r.fail_at(0, fmt::format("bad magic 0x{:08x}: not an MPEG-4-style bapbench stream", magic));
  const auto version = r.get<std::uint16_t>("version");
  if (version != kVersion) r.fail_at(4, fmt::format("unsupported version {} (this build reads {})", version, kVersion));
  const auto coder = r.get<std::uint8_t>("coder");
  if (coder > 1 || magic_of(static_cast<Backend>(coder)) != magic)
    r.fail_at(6, fmt::format("coder id {} does not match the magic", coder));
  h.backend = static_cast<Backend>(coder);
  r.get<std::uint8_t>("reserved");
  h.frames = r.get<std::uint32_t>("frame count");
  h.dofs = r.get<std::uint32_t>("dof count");
  if (h.frames == 0 || h.frames > kMaxFrames) r.fail_at(8, fmt::format("absurd frame count {}", h.frames));
  if (h.dofs == 0 || h.dofs > kMaxDofs) r.fail_at(12, fmt::format("absurd dof count {}", h.dofs));
  if (std::uint64_t{h.frames} * h.dofs > kMaxValues)
    r.fail_at(8, fmt::format("absurd size: {} frames × {} dofs", h.frames, h.dofs));
  h.fps = r.get<double>("fps");
  if (!std::isfinite(h.fps) || h.fps <= 0 || h.fps > 1e6) r.fail_at(16, fmt::format("absurd fps {}", h.fps));
  h.skeleton_hash = r.get<std::uint64_t>("skeleton hash");
  h.angle_unit_rad = r.get<double>("angle unit");
  h.translation_unit = r.get<double>("translation unit");
  for (double u : {h.angle_unit_rad, h.translation_unit})
    if (!std::isfinite(u) || u <= 0 || u > 1) r.fail_at(32, fmt::format("absurd unit {}", u));
  h.iframe_interval = r.get<std::uint32_t>("I-frame interval");
  h.segments = r.get<std::uint32_t>("segment count");
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  if (h.segments != segment_count(h.frames, h.iframe_interval))
    r.fail_at(52, fmt::format("{} segments claimed; {} frames with I-frame interval {} make {}", h.segments, h.frames,
                              h.iframe_interval, segment_count(h.frames, h.iframe_interval)));
  const std::uint64_t expected = kFixedHeaderBytes +
                                 std::uint64_t{h.dofs} * (kLayoutBytesPerColumn + kRangeBytesPerColumn) +
                                 std::uint64_t{h.segments} * 4 + std::uint64_t{h.segments} * h.dofs * 4 +
                                 h.payload_bytes + 4;
  if (expected != bytes.size())
    r.fail_at(bytes.size(), fmt::format("{}: the header describes {} bytes, the stream has {}",
                                        expected > bytes.size() ? "truncated" : "unexpected trailing data", expected,
                                        bytes.size()));
  const auto body = bytes.first(bytes.size() - 4);
  std::uint32_t stored;
  std::memcpy(&stored, bytes.data() + body.size(), 4);
  if (checksum32(body) != stored)
    r.fail_at(body.size(), fmt::format("checksum mismatch (stored 0x{:08x}, computed 0x{:08x}): corrupt stream",
                                       stored, checksum32(body)));

  h.rotation.resize(h.dofs);
  h.step.resize(h.dofs);
  h.range_min.resize(h.dofs);
  h.range_size.resize(h.dofs);
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    const std::size_t at = r.pos();
    h.rotation[c] = r.get<std::uint8_t>("column kind");
    const auto step = r.get<std::uint32_t>("column step");
    if (h.rotation[c] > 1) r.fail_at(at, fmt::format("column {}: bad kind {}", c, h.rotation[c]));
    if (step == 0 || step > static_cast<std::uint32_t>(kMaxStep))
      r.fail_at(at + 1, fmt::format("column {}: absurd step {}", c, step));
    h.step[c] = static_cast<std::int32_t>(step);
  }
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    const std::size_t at = r.pos();
    h.range_min[c] = r.get<std::int32_t>("range min");
    h.range_size[c] = r.get<std::uint16_t>("range size");
    if (h.range_min[c] > kMaxRangeMin || h.range_min[c] < -kMaxRangeMin)
      r.fail_at(at, fmt::format("column {}: absurd range minimum {}", c, h.range_min[c]));
    if (h.range_size[c] == 0 || h.range_size[c] + 1 > kMaxAlphabet)
      r.fail_at(at + 4, fmt::format("column {}: alphabet of {} symbols is outside 1..{}", c, h.range_size[c],
                                    kMaxAlphabet - 1));
  }
  h.segment_offset.resize(h.segments);
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const std::size_t at = r.pos();
    h.segment_offset[s] = r.get<std::uint32_t>("segment offset");
    const std::uint32_t prev = s ? h.segment_offset[s - 1] : 0;
    if ((s == 0 && h.segment_offset[s] != 0) || h.segment_offset[s] < prev || h.segment_offset[s] > h.payload_bytes)
      r.fail_at(at, fmt::format("segment {}: offset {} out of order or past the payload ({} bytes)", s,
                                h.segment_offset[s], h.payload_bytes));
  }
  // What the payload can physically hold, so a header cannot make callers allocate for frames that
  // are not there: every FBA frame ends with a flush of at least 2 bits, and the range coder narrows
  // by at least 16382/16383 per symbol.
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const std::uint64_t p_frames = h.segment_end_frame(s) - h.segment_first_frame(s) - 1;
    const std::uint64_t bits = std::uint64_t{h.segment_bytes(s)} * 8;
    const bool fits = h.backend == Backend::fba
                          ? p_frames * 2 <= bits
                          : static_cast<double>(p_frames * h.dofs) * kMinRangeBitsPerSymbol <= static_cast<double>(bits + 40);
    if (!fits)
      r.fail_at(kFixedHeaderBytes + h.dofs * (kLayoutBytesPerColumn + kRangeBytesPerColumn) + 4 * s,
                fmt::format("segment {}: {} frames cannot fit in {} payload bytes", s, p_frames, h.segment_bytes(s)));
  }
  h.intra_offset = r.pos();
  h.payload_offset = h.intra_offset + std::size_t{h.segments} * h.dofs * 4;
  return h;
}

}  // namespace bap::mpeg4::impl
