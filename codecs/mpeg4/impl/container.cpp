#include "codecs/mpeg4/impl/container.h"

#include <fmt/format.h>

#include <cmath>

#include "base/bytes.h"
#include "base/checksum.h"
#include "base/stream_header.h"
#include "codecs/mpeg4/impl/alphabet.h"

namespace bap::mpeg4::impl {

std::uint32_t segment_count(std::uint32_t frames, std::uint32_t iframe_interval) {
  if (iframe_interval == 0 || frames == 0) return 1;
  return static_cast<std::uint32_t>((std::uint64_t{frames} + iframe_interval - 1) / iframe_interval);
}

Encoded write_container(const Header& h, std::span<const std::int32_t> intra_rows, std::span<const std::byte> payload) {
  ByteWriter w;
  stream::write_prefix(w, magic_of(h.backend), kVersion, static_cast<std::uint8_t>(h.backend), 0,
                       {h.frames, h.dofs, h.fps, h.skeleton_hash});
  stream::write_units(w, {h.angle_unit_rad, h.translation_unit});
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
  const std::uint32_t magics[] = {kMagicFba, kMagicRange};
  stream::read_magic_version(r, magics, "MPEG-4-style bapbench", kVersion, kVersion);
  const auto magic = load_le<std::uint32_t>(bytes.data());
  const auto coder = r.get<std::uint8_t>("coder");
  if (coder > 1 || magic_of(static_cast<Backend>(coder)) != magic)
    r.fail_at(6, fmt::format("coder id {} does not match the magic", coder));
  h.backend = static_cast<Backend>(coder);
  r.get<std::uint8_t>("reserved");
  stream::read_shape_and_units(r, {kMaxFrames, kMaxDofs, kMaxValues}, h);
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
  stream::check_length(r, expected);
  stream::check_trailer_xxh32(bytes, file);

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
