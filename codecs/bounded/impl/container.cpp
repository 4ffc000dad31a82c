#include "codecs/bounded/impl/container.h"

#include <fmt/format.h>

#include <cmath>

#include "codecs/bounded/bounded.h"
#include "base/bytes.h"
#include "base/checksum.h"

namespace bap::bounded::impl {
namespace {
std::uint32_t xxh32(std::span<const std::byte> b) { return checksum32(b); }
const HeadFormat kHead{kMagic, kVersion, "bounded-rans", kMaxFrames, kMaxDofs, kMaxValues, kFixedHeaderBytes + 4, xxh32};
}  // namespace

std::uint32_t segment_count(std::uint32_t frames, std::uint32_t nd) {
  return nd == 0 ? 0 : static_cast<std::uint32_t>((std::uint64_t{frames} + nd - 1) / nd);
}

Encoded write_container(const Header& h, std::span<const std::byte> payload, std::size_t model_bytes) {
  ByteWriter w;
  write_head(w, kHead, h);
  w.put<std::uint32_t>(h.nd);
  w.put<std::uint32_t>(h.segments);
  w.put<std::uint32_t>(h.payload_bytes);
  write_geometry(w, h);
  for (std::uint8_t c : h.step_code) w.put<std::uint8_t>(c);
  for (std::uint32_t s = 0; s < h.segments; ++s) {
    w.put<std::uint32_t>(h.raw_bytes[s]);
    w.put<std::uint32_t>(h.rans_bytes[s]);
  }
  return seal(w, kHead, payload, model_bytes);
}

Header parse_header(std::span<const std::byte> bytes, const std::string& file) {
  ByteReader r(bytes, file);
  Header h;
  static_cast<StreamHead&>(h) = read_head(r, bytes, kHead);
  h.nd = r.get<std::uint32_t>("segment length");
  h.segments = r.get<std::uint32_t>("segment count");
  if (h.nd == 0 || h.segments != segment_count(h.frames, h.nd))
    r.fail_at(48, fmt::format("segment length {} and count {} do not fit {} frames", h.nd, h.segments, h.frames));
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  read_bone_count(r, h, r.remaining() - 4);  // ≥ 4: read_head checked the fixed header and trailer fit
  // Everything below is sized by bones, dofs and segments: check it fits the file before reading it.
  const std::uint64_t records = std::uint64_t{h.bones} * kBoneRecordBytes;
  const std::uint64_t tables = std::uint64_t{h.dofs} + std::uint64_t{h.segments} * 8;
  if (records + tables + h.payload_bytes + 4 != r.remaining())
    r.fail_at(r.pos(), fmt::format("sizes disagree with the file: {} bytes of bone records, {} of step codes and "
                                   "segment sizes and {} of payload, but {} bytes left",
                                   records, tables, h.payload_bytes, r.remaining() - 4 + 4));
  skip_geometry(r, h);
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
