// The decoder: per segment, the first row from varints, then a table walk of 8 interleaved rANS states.
#include <fmt/format.h>

#include <cstring>

#include "codecs/bounded/bounded.h"
#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/models.h"
#include "codecs/bounded/impl/steps.h"
#include "codecs/common/error.h"

namespace bap::bounded {
namespace {

using namespace impl;

// Per-column state the hot loop reads, packed together.
struct Col {
  const std::uint32_t* table;
  std::uint32_t escape;  // the model's escape symbol
  std::uint32_t shift;   // kProbBits − low bits
  std::uint32_t order2;  // 0 or 1
  std::uint32_t k1, k2;  // the previous two reconstructed integers (mod 2^32)
  double step;
};

struct Raw {
  const std::byte* p;
  const std::byte* end;
  std::size_t base;  // file offset of the raw stream's first byte
  const std::byte* begin;
  const std::string* file;
  std::uint32_t varint() {
    std::uint32_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (p == end) throw InputError::at_byte(*file, base + static_cast<std::size_t>(p - begin), "raw stream ends inside a value");
      const auto b = static_cast<std::uint8_t>(*p++);
      v |= static_cast<std::uint32_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    throw InputError::at_byte(*file, base + static_cast<std::size_t>(p - begin), "varint longer than 5 bytes");
  }
};

[[noreturn]] void words_exhausted(const std::string& file, std::size_t at, std::uint32_t s) {
  throw InputError::at_byte(file, at, fmt::format("segment {}: rANS stream ends before its symbols do", s));
}

template <bool kUnused = false>
void decode_segment(const Header& h, std::span<const std::byte> bytes, std::uint32_t s, std::vector<Col>& col,
                    MotionMatrix& out, const std::string& file) {
  const std::uint32_t m = h.dofs;
  const std::byte* at = bytes.data() + h.segment_at[s];
  const auto& all = models();
  for (std::uint32_t c = 0; c < m; ++c) {
    std::uint16_t v;
    std::memcpy(&v, at + 2 * c, 2);
    const std::uint32_t mi = v & 0xff, b = (v >> 8) & 0x7f;
    if ((v & 0x7080) != 0 || mi >= static_cast<std::uint32_t>(kModels) || b > static_cast<std::uint32_t>(kMaxLowBits))
      throw InputError::at_byte(file, h.segment_at[s] + 2 * c, fmt::format("segment {} column {}: bad model 0x{:04x}", s, c, v));
    col[c].table = all[mi].table.data();
    col[c].escape = static_cast<std::uint32_t>(all[mi].alphabet);
    col[c].shift = static_cast<std::uint32_t>(kProbBits) - b;
    col[c].order2 = v >> 15;
  }
  const std::byte* raw_begin = at + 2 * m;
  Raw raw{raw_begin, raw_begin + h.raw_bytes[s], h.segment_at[s] + 2 * m, raw_begin, &file};
  const std::uint32_t first = h.first_frame(s), end = h.end_frame(s);
  float* row = out.data() + std::size_t{first} * m;
  for (std::uint32_t c = 0; c < m; ++c) {
    const auto k = static_cast<std::uint32_t>(unzigzag(raw.varint()));
    col[c].k1 = col[c].k2 = k;
    row[c] = value_of(static_cast<std::int32_t>(k), col[c].step);
  }
  const std::byte* rans = raw.end;
  const std::size_t rans_at = h.segment_at[s] + 2 * m + h.raw_bytes[s];
  if (end - first > 1) {
    std::uint32_t x[kLanes];
    std::memcpy(x, rans, kStateBytes);
    for (std::uint32_t l = 0; l < kLanes; ++l)
      if (x[l] < kRansLow) throw InputError::at_byte(file, rans_at + 4 * l, fmt::format("segment {}: bad rANS state", s));
    const std::byte* w = rans + kStateBytes;
    const std::byte* wend = rans + h.rans_bytes[s];
    std::uint32_t lane = 0;
    for (std::uint32_t t = first + 1; t < end; ++t) {
      row += m;
      for (std::uint32_t c = 0; c < m; ++c) {
        Col& cc = col[c];
        std::uint32_t st = x[lane];
        const std::uint32_t e = cc.table[st & (kProbScale - 1)];
        std::uint32_t hi = e & 0xff;
        st = ((e >> 8) & 0xfff) * (st >> kProbBits) + (e >> 20);
        if (st < kRansLow) {
          if (w == wend) words_exhausted(file, rans_at, s);
          std::uint16_t word;
          std::memcpy(&word, w, 2);
          w += 2;
          st = (st << 16) | word;
        }
        const std::uint32_t slot = st & (kProbScale - 1);
        const std::uint32_t lo = slot >> cc.shift;
        st = ((st >> kProbBits) << cc.shift) + (slot & ((1u << cc.shift) - 1));
        if (st < kRansLow) {
          if (w == wend) words_exhausted(file, rans_at, s);
          std::uint16_t word;
          std::memcpy(&word, w, 2);
          w += 2;
          st = (st << 16) | word;
        }
        x[lane] = st;
        lane = (lane + 1) & (kLanes - 1);
        if (hi == cc.escape) [[unlikely]]
          hi = raw.varint();
        const auto z = static_cast<std::uint32_t>((std::uint64_t{hi} << (kProbBits - cc.shift)) | lo);
        const auto r = static_cast<std::uint32_t>(unzigzag(z));
        const std::uint32_t k = cc.k1 + cc.order2 * (cc.k1 - cc.k2) + r;
        cc.k2 = cc.k1;
        cc.k1 = k;
        row[c] = value_of(static_cast<std::int32_t>(k), cc.step);
      }
    }
    for (std::uint32_t l = 0; l < kLanes; ++l)
      if (x[l] != kRansLow)
        throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS states do not return to their start", s));
    if (w != wend) throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS stream has bytes left over", s));
  }
  if (raw.p != raw.end)
    throw InputError::at_byte(file, raw.base, fmt::format("segment {}: raw stream has bytes left over", s));
}

void decode_all(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  const Header h = parse_header(bytes, file);
  if (out.rows() != static_cast<Eigen::Index>(h.frames) || out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(fmt::format("bounded-rans: output is {}×{} but {} holds {}×{}", out.rows(), out.cols(), file,
                                 h.frames, h.dofs));
  std::vector<Col> col(h.dofs);
  for (std::uint32_t c = 0; c < h.dofs; ++c) col[c].step = step_of(h.step_base, h.step_code[c]);
  for (std::uint32_t s = 0; s < h.segments; ++s) decode_segment(h, bytes, s, col, out, file);
}

}  // namespace

StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) {
  const Header h = parse_header(bytes, file);
  StreamInfo info;
  info.codec = "bounded-rans";
  info.frames = h.frames;
  info.dofs = h.dofs;
  info.fps = h.fps;
  info.skeleton_hash = h.skeleton_hash;
  return info;
}

void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) { decode_all(bytes, out, file); }
void decode_scalar(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  decode_all(bytes, out, file);
}

std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file) {
  const Header h = parse_header(bytes, file);
  // The model tables a stream can touch (at most one per column) and the per-column state.
  const std::size_t tables = std::min<std::size_t>(h.dofs, kModels) * kProbScale * 4;
  return tables + std::size_t{h.dofs} * sizeof(Col);
}

}  // namespace bap::bounded
