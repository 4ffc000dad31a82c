// The decoder: per segment, the first row from varints, then a table walk of 8 interleaved rANS states.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <memory>

#include "codecs/bounded/bounded.h"
#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/decoder.h"
#include "codecs/bounded/impl/models.h"
#include "codecs/bounded/impl/steps.h"
#include "base/arch.h"
#include "base/error.h"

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

// Pass 1: every zigzagged residual of a segment into z, in decode order; lanes unrolled so the
// states live in registers.
void decode_symbols(const std::byte* rans, std::size_t rans_bytes, std::size_t count, const std::vector<Col>& col,
                    DecodePath path, const LaneColumns& lanes, std::uint32_t* z, Raw& raw, const std::string& file,
                    std::size_t rans_at, std::uint32_t s) {
  std::uint32_t x[kLanes];
  std::memcpy(x, rans, kStateBytes);
  for (std::uint32_t l = 0; l < kLanes; ++l)
    if (x[l] < kRansLow) throw InputError::at_byte(file, rans_at + 4 * l, fmt::format("segment {}: bad rANS state", s));
  Words words{rans + kStateBytes, rans + rans_bytes};
  const auto m = static_cast<std::uint32_t>(col.size());
  std::uint32_t c = 0;
  std::size_t i = 0;
#if BAP_ARCH_X86_64
  if (path == DecodePath::avx512) i = decode_groups_avx512(x, words.w, words.end, 0, count, c, m, lanes, z, raw);
  else if (path == DecodePath::avx2) i = decode_groups_avx2(x, words.w, words.end, 0, count, c, m, lanes, z, raw);
#elif BAP_ARCH_AARCH64
  if (path == DecodePath::neon) i = decode_groups_neon(x, words.w, words.end, 0, count, c, m, lanes, z, raw);
#endif
  // Groups of kLanes values, one a lane: every high part (table walk), then every low part (uniform).
  for (; i < count; i += kLanes) {
    const int n_g = static_cast<int>(std::min<std::size_t>(kLanes, count - i));
    std::uint32_t hi[kLanes], lo[kLanes], cs[kLanes];
#pragma GCC unroll 16
    for (int l = 0; l < n_g; ++l) {
      cs[l] = c;
      c = c + 1 == m ? 0 : c + 1;
      const std::uint32_t e = col[cs[l]].table[x[l] & (kProbScale - 1)];
      hi[l] = e & 0xff;
      x[l] = words.refill(((e >> 8) & 0xfff) * (x[l] >> kProbBits) + (e >> 20));
    }
#pragma GCC unroll 16
    for (int l = 0; l < n_g; ++l) {
      const std::uint32_t shift = col[cs[l]].shift;
      lo[l] = 0;
      if (shift != kProbBits) {  // the step is the identity without low bits
        const std::uint32_t slot = x[l] & (kProbScale - 1);
        lo[l] = slot >> shift;
        x[l] = words.refill(((x[l] >> kProbBits) << shift) + (slot & ((1u << shift) - 1)));
      }
    }
    for (int l = 0; l < n_g; ++l) {
      const Col& cc = col[cs[l]];
      if (hi[l] == cc.escape) [[unlikely]]
        hi[l] = raw.varint();
      z[i + static_cast<std::size_t>(l)] = static_cast<std::uint32_t>((std::uint64_t{hi[l]} << (kProbBits - cc.shift)) | lo[l]);
    }
  }
  if (words.overrun) throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS stream ends before its symbols do", s));
  for (std::uint32_t l = 0; l < kLanes; ++l)
    if (x[l] != kRansLow)
      throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS states do not return to their start", s));
  if (words.w != words.end)
    throw InputError::at_byte(file, rans_at, fmt::format("segment {}: rANS stream has bytes left over", s));
}

// k = k1 + (o & (k1 − k2)) + unzigzag(z) per column (o all ones for order 2), then float(k · step):
// no aliasing and no multiply, so it vectorises (an AVX2 clone where the CPU has it; NEON on aarch64).
#if BAP_ARCH_X86_64
#define BAP_AVX2_CLONE __attribute__((target_clones("avx2", "default")))
#else
#define BAP_AVX2_CLONE
#endif
BAP_AVX2_CLONE void reconstruct_rows(std::uint32_t* __restrict hist, const double* __restrict step, const std::uint32_t* __restrict z,
                      float* __restrict out, std::uint32_t m, std::uint32_t rows) {
  std::uint32_t* __restrict k1 = hist;
  std::uint32_t* __restrict k2 = hist + m;
  const std::uint32_t* __restrict o = hist + 2 * m;
  for (std::uint32_t t = 0; t < rows; ++t, z += m, out += m) {
    for (std::uint32_t c = 0; c < m; ++c) {
      const std::uint32_t zc = z[c];
      const std::uint32_t r = (zc >> 1) ^ (0u - (zc & 1));
      const std::uint32_t a = k1[c], k = a + (o[c] & (a - k2[c])) + r;
      k2[c] = a;
      k1[c] = k;
      out[c] = static_cast<float>(static_cast<double>(static_cast<std::int32_t>(k)) * step[c]);
    }
  }
}

void decode_segment(const Header& h, std::span<const std::byte> bytes, std::uint32_t s, std::vector<Col>& col,
                    std::uint32_t* z, std::vector<std::uint32_t>& hist, const std::vector<double>& steps,
                    DecodePath path, LaneColumns& lanes, float* row, const std::string& file) {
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
  if (path != DecodePath::scalar) {  // the SIMD paths read lanes
    const auto table0 = reinterpret_cast<std::uintptr_t>(all[0].table.data());
    for (std::uint32_t j = 0; j < m + kLanes; ++j) {
      const Col& cc = col[j % m];
      lanes.table[j] = static_cast<std::int32_t>((reinterpret_cast<std::uintptr_t>(cc.table) - table0) / 4);
      lanes.shift[j] = static_cast<std::int32_t>(cc.shift);
      lanes.escape[j] = static_cast<std::int32_t>(cc.escape);
    }
  }
  const std::byte* raw_begin = at + 2 * m;
  Raw raw{raw_begin, raw_begin + h.raw_bytes[s], h.segment_at[s] + 2 * m, raw_begin, &file};
  const std::uint32_t first = h.first_frame(s), end = h.end_frame(s);
  for (std::uint32_t c = 0; c < m; ++c) {
    const auto k = static_cast<std::uint32_t>(unzigzag(raw.varint()));
    hist[c] = hist[m + c] = k;
    hist[2 * m + c] = 0u - col[c].order2;  // a mask
    row[c] = value_of(static_cast<std::int32_t>(k), steps[c]);
  }
  const std::byte* rans = raw.end;
  const std::size_t rans_at = h.segment_at[s] + 2 * m + h.raw_bytes[s];
  if (end - first > 1) {
    const std::size_t count = std::size_t{end - first - 1} * m;
    decode_symbols(rans, h.rans_bytes[s], count, col, path, lanes, z, raw, file, rans_at, s);
    // Pass 2: prediction and floats, row by row, on column arrays (vectorised across columns).
    reconstruct_rows(hist.data(), steps.data(), z, row + m, m, end - first - 1);
  }
  if (raw.p != raw.end)
    throw InputError::at_byte(file, raw.base, fmt::format("segment {}: raw stream has bytes left over", s));
}

// What decoding one segment needs besides the stream, sized once per stream.
struct SegmentDecoder {
  Header h;
  DecodePath path;
  std::vector<Col> col;
  std::unique_ptr<std::uint32_t[]> z;  // the longest segment's residuals (pass 1 writes each before pass 2 reads it)
  std::vector<double> steps;
  std::vector<std::uint32_t> hist;  // k1, k2, predictor per column
  LaneColumns lanes;
  SegmentDecoder(std::span<const std::byte> bytes, const std::string& file, DecodePath p)
      : h(parse_header(bytes, file)), path(p), col(h.dofs),
        z(std::make_unique_for_overwrite<std::uint32_t[]>(std::size_t{std::min(h.nd, h.frames)} * h.dofs)),
        steps(h.dofs), hist(3 * std::size_t{h.dofs}) {
    for (std::uint32_t c = 0; c < h.dofs; ++c) steps[c] = step_of(h.step_base, h.step_code[c]);
    if (path != DecodePath::scalar) {  // the SIMD paths read lanes
      lanes.table.resize(h.dofs + kLanes);
      lanes.shift.resize(h.dofs + kLanes);
      lanes.escape.resize(h.dofs + kLanes);
    }
  }
  // Segment s into rows (its first row first).
  void run(std::span<const std::byte> bytes, std::uint32_t s, float* rows, const std::string& file) {
    decode_segment(h, bytes, s, col, z.get(), hist, steps, path, lanes, rows, file);
  }
};

void decode_all(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file, DecodePath path) {
  SegmentDecoder d(bytes, file, path);
  const Header& h = d.h;
  if (out.rows() != static_cast<Eigen::Index>(h.frames) || out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(fmt::format("bounded-rans: output is {}×{} but {} holds {}×{}", out.rows(), out.cols(), file,
                                 h.frames, h.dofs));
  for (std::uint32_t s = 0; s < h.segments; ++s) d.run(bytes, s, out.data() + std::size_t{h.first_frame(s)} * h.dofs, file);
}

DecodePath checked_path(DecodePath path) {
  if (!decode_path_supported(path))
    throw UsageError(fmt::format("bounded-rans: decoder={} needs an instruction set this CPU lacks", decode_path_name(path)));
  return path == DecodePath::automatic ? best_decode_path() : path;
}

}  // namespace

namespace impl {
// have_avx2/have_avx512 live beside their loops on x86-64 (rans_avx2.cpp, rans_avx512.cpp).
#if !BAP_ARCH_X86_64
bool have_avx2() { return false; }
bool have_avx512() { return false; }
#endif
bool have_neon() { return BAP_ARCH_AARCH64 != 0; }
}  // namespace impl

StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) {
  return impl::stream_info_of("bounded-rans", bytes, parse_header(bytes, file));
}

DecodePath best_decode_path() {
  if (have_neon()) return DecodePath::neon;
  return have_avx512() ? DecodePath::avx512 : have_avx2() ? DecodePath::avx2 : DecodePath::scalar;
}

bool decode_path_supported(DecodePath p) {
  switch (p) {
    case DecodePath::automatic:
    case DecodePath::scalar: return true;
    case DecodePath::avx2: return have_avx2();
    case DecodePath::avx512: return have_avx512();
    case DecodePath::neon: return have_neon();
  }
  return false;
}

const char* decode_path_name(DecodePath p) {
  switch (p) {
    case DecodePath::automatic: return "auto";
    case DecodePath::scalar: return "scalar";
    case DecodePath::avx2: return "avx2";
    case DecodePath::avx512: return "avx512";
    case DecodePath::neon: return "neon";
  }
  return "?";
}

void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file, DecodePath path) {
  decode_all(bytes, out, file, checked_path(path));
}

struct SegmentSampler::State {
  std::span<const std::byte> bytes;
  std::string file;
  SegmentDecoder d;
  std::vector<float> rows;  // the segment last decoded
  std::uint32_t held = ~0u;
  State(std::span<const std::byte> b, const std::string& f, DecodePath p) : bytes(b), file(f), d(b, f, checked_path(p)) {
    rows.resize(std::size_t{std::min(d.h.nd, d.h.frames)} * d.h.dofs);
  }
};

SegmentSampler::SegmentSampler(std::span<const std::byte> bytes, const std::string& file, DecodePath path)
    : s_(std::make_unique<State>(bytes, file, path)) {}
SegmentSampler::~SegmentSampler() = default;
Eigen::Index SegmentSampler::frames() const { return s_->d.h.frames; }
Eigen::Index SegmentSampler::dofs() const { return s_->d.h.dofs; }

void SegmentSampler::sample(Eigen::Index t, std::span<float> pose) {
  check_sample_args(t, pose, frames(), dofs());
  const Header& h = s_->d.h;
  const auto seg = static_cast<std::uint32_t>(t) / h.nd;
  // Every sample decodes its whole segment (no cache: a player's next pose is usually in another one).
  s_->d.run(s_->bytes, seg, s_->rows.data(), s_->file);
  const std::size_t at = std::size_t{static_cast<std::uint32_t>(t) - h.first_frame(seg)} * h.dofs;
  std::copy_n(s_->rows.data() + at, h.dofs, pose.data());
}
void decode_scalar(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  decode_all(bytes, out, file, DecodePath::scalar);
}

std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file) {
  const Header h = parse_header(bytes, file);
  // The model tables a stream can touch (at most one per column) and the per-column state.
  const std::size_t tables = std::min<std::size_t>(h.dofs, kModels) * kProbScale * 4;
  return tables + std::size_t{h.dofs} * sizeof(Col);
}

}  // namespace bap::bounded
