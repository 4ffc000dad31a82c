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

// Refills a state below 2^16 from the word stream. A branch, not a select: the select would chain
// every lane's state through the stream pointer, and the branch predicts well at these rates.
// Past the stream's end it reads nothing and flags the overrun (checked once per segment).
struct Words {
  const std::byte* w;
  const std::byte* end;
  std::uint32_t overrun = 0;
  std::uint32_t refill(std::uint32_t x) {
    if (x < kRansLow) {
      if (w == end) [[unlikely]] {
        overrun = 1;
        return kRansLow;
      }
      std::uint16_t word;
      std::memcpy(&word, w, 2);
      w += 2;
      x = (x << 16) | word;
    }
    return x;
  }
};

inline std::uint32_t symbol_step(std::uint32_t& x, const Col& cc, Words& words, std::uint32_t& lo) {
  const std::uint32_t e = cc.table[x & (kProbScale - 1)];
  x = words.refill(((e >> 8) & 0xfff) * (x >> kProbBits) + (e >> 20));
  lo = 0;
  if (cc.shift != kProbBits) {  // low bits (the step is the identity when there are none)
    const std::uint32_t slot = x & (kProbScale - 1);
    lo = slot >> cc.shift;
    x = words.refill(((x >> kProbBits) << cc.shift) + (slot & ((1u << cc.shift) - 1)));
  }
  return e & 0xff;
}

// Pass 1: every zigzagged residual of a segment into z, in decode order; lanes unrolled by 8 so the
// states live in registers.
void decode_symbols(const std::byte* rans, std::size_t rans_bytes, std::size_t count, const std::vector<Col>& col,
                    std::uint32_t* z, Raw& raw, const std::string& file, std::size_t rans_at, std::uint32_t s) {
  std::uint32_t x[kLanes];
  std::memcpy(x, rans, kStateBytes);
  for (std::uint32_t l = 0; l < kLanes; ++l)
    if (x[l] < kRansLow) throw InputError::at_byte(file, rans_at + 4 * l, fmt::format("segment {}: bad rANS state", s));
  Words words{rans + kStateBytes, rans + rans_bytes};
  const auto m = static_cast<std::uint32_t>(col.size());
  std::uint32_t c = 0;
  auto one = [&](std::uint32_t& state, std::size_t i) {
    const Col& cc = col[c];
    std::uint32_t lo;
    std::uint32_t hi = symbol_step(state, cc, words, lo);
    if (hi == cc.escape) [[unlikely]]
      hi = raw.varint();
    z[i] = static_cast<std::uint32_t>((std::uint64_t{hi} << (kProbBits - cc.shift)) | lo);
    c = c + 1 == m ? 0 : c + 1;
  };
  std::size_t i = 0;
  for (; i + kLanes <= count; i += kLanes) {
#pragma GCC unroll 8
    for (int l = 0; l < kLanes; ++l) one(x[l], i + static_cast<std::size_t>(l));
  }
  for (int l = 0; i < count; ++i, ++l) one(x[l], i);
  if (words.overrun) throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS stream ends before its symbols do", s));
  for (std::uint32_t l = 0; l < kLanes; ++l)
    if (x[l] != kRansLow)
      throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS states do not return to their start", s));
  if (words.w != words.end)
    throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS stream has bytes left over", s));
}

template <bool kUnused = false>
void decode_segment(const Header& h, std::span<const std::byte> bytes, std::uint32_t s, std::vector<Col>& col,
                    std::vector<std::uint32_t>& z, std::vector<std::uint32_t>& hist, const std::vector<double>& steps, MotionMatrix& out, const std::string& file) {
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
    hist[c] = hist[m + c] = k;
    hist[2 * m + c] = col[c].order2;
    row[c] = value_of(static_cast<std::int32_t>(k), steps[c]);
  }
  const std::byte* rans = raw.end;
  const std::size_t rans_at = h.segment_at[s] + 2 * m + h.raw_bytes[s];
  if (end - first > 1) {
    const std::size_t count = std::size_t{end - first - 1} * m;
    z.resize(count);  // reserved for the longest segment by the caller: no allocation here
    decode_symbols(rans, h.rans_bytes[s], count, col, z.data(), raw, file, rans_at, s);
    // Pass 2: prediction and floats, row by row, on column arrays (vectorised across columns).
    std::uint32_t* k1 = hist.data();
    std::uint32_t* k2 = k1 + m;
    const std::uint32_t* o = k2 + m;
    const double* step = steps.data();
    const std::uint32_t* zr = z.data();
    for (std::uint32_t t = first + 1; t < end; ++t, zr += m) {
      row += m;
      for (std::uint32_t c = 0; c < m; ++c) {
        const std::uint32_t zc = zr[c];
        const std::uint32_t r = (zc >> 1) ^ (0u - (zc & 1));
        const std::uint32_t a = k1[c], k = a + o[c] * (a - k2[c]) + r;
        k2[c] = a;
        k1[c] = k;
        row[c] = static_cast<float>(static_cast<double>(static_cast<std::int32_t>(k)) * step[c]);
      }
    }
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
  std::vector<std::uint32_t> z;
  z.reserve(std::size_t{std::min(h.nd, h.frames)} * h.dofs);
  std::vector<double> steps(h.dofs);
  for (std::uint32_t c = 0; c < h.dofs; ++c) steps[c] = step_of(h.step_base, h.step_code[c]);
  std::vector<std::uint32_t> hist(3 * std::size_t{h.dofs});  // k1, k2, predictor per column
  for (std::uint32_t s = 0; s < h.segments; ++s) decode_segment(h, bytes, s, col, z, hist, steps, out, file);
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
