// The decoder: header checks before anything is read, then per segment one table lookup and one
// add per value (the loop the harness measures: branch-free, no allocation), in the loop the
// run-time dispatch picks (impl/decode_kernels.h).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/bapindex/impl/format.h"
#include "base/arch.h"
#include "base/bytes.h"
#include "base/checksum.h"
#include "base/stream_header.h"
#include "base/error.h"
#include "codecs/common/xxh3_stripes.h"

namespace bap::bapindex {

namespace {

using impl::Layout;

struct SegmentView {
  const std::byte* table;
  const std::byte* floats;
  const std::byte* indices;
  std::size_t rows;
  std::size_t index_offset;  // file offset of `indices`, for errors
};

// "d only": d̂ rows of one segment (scalar; callers that integrate themselves).
template <Layout L>
std::uint32_t decode_d_segment(const SegmentView& v, std::size_t m, std::size_t fdf, int bits, float* out,
                               const std::byte* prev_floats_row) {
  const std::uint32_t mask = (1u << bits) - 1;
  const std::size_t w = m - fdf;
  std::uint32_t acc = 0;
  for (std::size_t r = 0; r < v.rows; ++r) {
    float* x = out + r * m;
    const std::byte* f = v.floats + r * fdf * 4;
    // d̂ = X̂[i] − X̂[i−1] for the float columns, the table entry for the others.
    const std::byte* pf = r == 0 ? prev_floats_row : f - fdf * 4;
    for (std::size_t c = 0; c < fdf; ++c) x[c] = load_le<float>(f + 4 * c) - load_le<float>(pf + 4 * c);
    for (std::size_t c = 0; c < w; ++c) {
      const std::size_t j = r * w + c;
      const std::uint32_t k = impl::index_at<L>(v.indices, j, bits, mask);
      acc |= k;
      x[fdf + c] = load_le<float>(v.table + 4 * (k & mask));
    }
  }
  return acc;
}

[[noreturn]] void bad_index(const SegmentView& v, std::size_t w, int bits, bool two_bytes, const std::string& file) {
  const std::uint32_t limit = 1u << bits;
  for (std::size_t j = 0; j < v.rows * w; ++j) {
    const std::uint32_t k = two_bytes ? load_le<std::uint16_t>(v.indices + 2 * j) : static_cast<std::uint32_t>(v.indices[j]);
    if (k >= limit)
      throw InputError::at_byte(file, v.index_offset + (two_bytes ? 2 : 1) * j,
                                fmt::format("index {} is outside the table's range 0..{} (b = {})", k, limit - 1, bits));
  }
  throw InputError::at_byte(file, v.index_offset, "index outside the table's range");
}

// A NaN or infinite table entry (possible only in a crafted file: the checksum catches corruption).
// `wide`: the CPU has AVX-512 (the loop below then runs only to find the bad entry).
void check_table(const std::byte* table, int bits, std::size_t offset, const std::string& file, bool wide) {
  const std::size_t K = std::size_t{1} << bits;
  if (wide) {  // only where the AVX-512 loop runs (impl::is_avx512_kernel)
#if BAP_ARCH_X86_64
    if (!impl::table_has_nonfinite_avx512(table, bits)) return;
#endif
  } else {
    // |x| ≥ 0x7f800000 (all exponent bits set) exactly when |x| + 2^23 reaches bit 31: an OR of sums,
    // which the compiler vectorises, where a compare per entry stays scalar (it runs every decode).
    std::uint32_t sums = 0;
    for (std::size_t t = 0; t < K; ++t) sums |= (load_le<std::uint32_t>(table + 4 * t) & 0x7fffffffu) + 0x00800000u;
    if (!(sums & 0x80000000u)) return;
  }
  for (std::size_t t = 0; t < K; ++t)
    if (!std::isfinite(load_le<float>(table + 4 * t)))
      throw InputError::at_byte(file, offset + 4 * t, fmt::format("table entry {} is not a finite number", t));
}

// Stream column j is motion column order[j]: move each row's values to their columns, in place
// through a stack row (m ≤ kMaxDofs).
void apply_order(const std::byte* order, std::size_t rows, std::size_t m, float* X) {
  float row[kMaxDofs];
  for (std::size_t i = 0; i < rows; ++i) {
    float* x = X + i * m;
    std::memcpy(row, x, m * 4);
    for (std::size_t j = 0; j < m; ++j) x[load_le<std::uint16_t>(order + 2 * j)] = row[j];
  }
}

// The trailer against the checksum of every byte before it (the file length is already checked).
void check_checksum(std::span<const std::byte> bytes, std::uint32_t computed, const std::string& file) {
  stream::check_trailer(bytes, computed, file);
}

void check_trailer(std::span<const std::byte> bytes, const Header& h, const std::string& file) {
  const auto body = bytes.first(bytes.size() - kTrailerBytes);
  check_checksum(bytes, h.version == 1 ? checksum32(body) : checksum_xxh3_32(body), file);
}

// Every segment, or (a sampler) only those through X̂ row `through_row`, left in stream column order.
template <bool DOnly>
void decode_segments(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file, const Header& h,
                     impl::SegmentKernel kernel, bool wide_table_check, Xxh3Stripes* hash,
                     std::size_t through_row = SIZE_MAX) {
  const Shape s = h.shape();
  const std::size_t n = h.n, m = h.m, fdf = h.fdf;
  const std::size_t want_rows = DOnly ? n - 1 : n;
  if (static_cast<std::size_t>(out.rows()) != want_rows || static_cast<std::size_t>(out.cols()) != m)
    throw UsageError(fmt::format("bapindex: {}: output is {}×{}, stream needs {}×{}", file, out.rows(), out.cols(),
                                 want_rows, m));
  const std::byte* base = bytes.data();
  const std::byte* I = base + kHeaderFixedBytes;
  float* X = out.data();
  if constexpr (!DOnly) std::memcpy(X, I, m * 4);
  const std::size_t rows_total = n - 1, nd = effective_nd(s), segs = segment_count(s);
  const std::size_t table_bytes = std::size_t{4} << h.bits;
  const Layout layout = h.pack ? Layout::packed : (h.bits <= 8 ? Layout::u8 : Layout::u16);
  const bool may_overflow = !h.pack && h.bits % 8 != 0;
  std::size_t off = kHeaderFixedBytes + 4 * m + order_bytes(s);
  const std::byte* prev_floats = I;
  const std::byte* file_end = base + bytes.size();
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t row0 = k * nd, rows = k + 1 < segs ? nd : rows_total - row0;
    if (row0 + 1 > through_row) return;
    const std::uint32_t word = load_le<std::uint32_t>(base + off);
    if (word != impl::segment_word(static_cast<std::uint32_t>(rows), h.bits))
      throw InputError::at_byte(file, off,
                                fmt::format("segment {} word 0x{:08x}: expected {} rows and b = {}", k, word, rows, h.bits));
    SegmentView v;
    v.table = base + off + kSegmentOverheadBytes;
    v.floats = v.table + table_bytes;
    v.indices = v.floats + rows * fdf * 4;
    v.rows = rows;
    v.index_offset = static_cast<std::size_t>(v.indices - base);
    check_table(v.table, h.bits, off + kSegmentOverheadBytes, file, wide_table_check);
    float* seg_out = DOnly ? X + row0 * m : X + (row0 + 1) * m;
    const float* prev = DOnly ? nullptr : X + row0 * m;
    std::uint32_t acc = 0;
    if constexpr (DOnly) {
      switch (layout) {
        case Layout::u8: acc = decode_d_segment<Layout::u8>(v, m, fdf, h.bits, seg_out, prev_floats); break;
        case Layout::u16: acc = decode_d_segment<Layout::u16>(v, m, fdf, h.bits, seg_out, prev_floats); break;
        case Layout::packed: acc = decode_d_segment<Layout::packed>(v, m, fdf, h.bits, seg_out, prev_floats); break;
      }
    } else {
      const impl::SegmentArgs args{v.table, v.floats, v.indices, file_end,         rows,         m,
                                   fdf,     h.bits,   layout,    seg_out,  prev, hash, rows_total - row0 - rows,
                                   k + 1 == segs};
      acc = kernel(args);
    }
    if (may_overflow && (acc >> h.bits) != 0) bad_index(v, m - fdf, h.bits, h.bits > 8, file);
    if (rows > 0) prev_floats = v.floats + (rows - 1) * fdf * 4;
    off += kSegmentOverheadBytes + table_bytes + rows * fdf * 4 + segment_index_bytes(s, rows);
  }
  if (h.ordered && through_row == SIZE_MAX) apply_order(base + h.order_offset, want_rows, m, X);
}

template <bool DOnly>
void decode_impl(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file, const DecodeOptions& o) {
  const impl::SegmentKernel kernel = impl::kernel_for(o.path);
  // The table check goes 16 entries a vector beside the AVX-512 loop (the other paths keep the
  // portable one, so the callgrind gate, which runs AVX2, counts what it did).
  const bool wide_table_check = impl::is_avx512_kernel(kernel);
  // A version-2 stream long enough for XXH3's stripes is verified while it is decoded (the AVX-512
  // loop runs the hash beside its lookups; others leave it to the end); a mismatch still wins over
  // any other error the corrupt bytes cause. Shorter and version-1 streams are verified first.
  const Header h = read_header(bytes, file, false);
  const bool verify_while_decoding =
      !DOnly && o.verify && h.version >= 2 && bytes.size() - kTrailerBytes >= Xxh3Stripes::kMinBytes;
  if (o.verify && !verify_while_decoding) check_trailer(bytes, h, file);
  alignas(64) Xxh3Stripes hash(bytes.first(bytes.size() - kTrailerBytes));
  try {
    decode_segments<DOnly>(bytes, out, file, h, kernel, wide_table_check, verify_while_decoding ? &hash : nullptr);
  } catch (const InputError&) {
    if (verify_while_decoding) check_checksum(bytes, static_cast<std::uint32_t>(hash.digest()), file);
    throw;
  }
  if (verify_while_decoding) check_checksum(bytes, static_cast<std::uint32_t>(hash.digest()), file);
}

// Poses from the first row: X̂ row t is I plus the differences through t, so the segments up to
// t's are decoded (by the loop decode runs) into a whole-stream scratch matrix, and row t reordered.
class PrefixSampler final : public PoseSampler {
 public:
  PrefixSampler(std::span<const std::byte> bytes, const std::string& file, const DecodeOptions& o)
      : bytes_(bytes), file_(file), h_(read_header(bytes, file, false)), kernel_(impl::kernel_for(o.path)),
        scratch_(h_.n, h_.m) {
    decode_impl<false>(bytes_, scratch_, file_, o);  // every check a decode makes (checksum too), once
  }
  Eigen::Index frames() const override { return scratch_.rows(); }
  Eigen::Index dofs() const override { return scratch_.cols(); }
  void sample(Eigen::Index t, std::span<float> pose) override {
    check_sample_args(t, pose, frames(), dofs());
    decode_segments<false>(bytes_, scratch_, file_, h_, kernel_, impl::is_avx512_kernel(kernel_), nullptr,
                           static_cast<std::size_t>(t));
    const float* row = scratch_.row(t).data();
    if (!h_.ordered) {
      std::copy_n(row, h_.m, pose.data());
      return;
    }
    const std::byte* order = bytes_.data() + h_.order_offset;
    for (std::size_t j = 0; j < h_.m; ++j) pose[load_le<std::uint16_t>(order + 2 * j)] = row[j];
  }

 private:
  std::span<const std::byte> bytes_;
  std::string file_;
  Header h_;
  impl::SegmentKernel kernel_;
  MotionMatrix scratch_;
};

}  // namespace

std::unique_ptr<PoseSampler> open_sampler(std::span<const std::byte> bytes, const std::string& file,
                                          const DecodeOptions& o) {
  return std::make_unique<PrefixSampler>(bytes, file, o);
}

Header read_header(std::span<const std::byte> bytes, const std::string& file, bool verify) {
  ByteReader r(bytes, file);
  Header h;
  h.version = stream::read_magic_version(r, std::span(&kMagic, 1), "BAP-Indexing", 1, kVersion);
  const std::uint16_t flags = r.get<std::uint16_t>("flags");
  const std::uint16_t known = h.version == 1 ? impl::kKnownFlagsV1 : impl::kKnownFlags;
  if (flags & ~known) r.fail_at(6, fmt::format("unknown flags 0x{:04x}", flags));
  h.ordered = flags & impl::kFlagColumnOrder;
  h.pack = flags & impl::kFlagPack;
  h.closed_loop = flags & impl::kFlagClosedLoop;
  h.unwrap = flags & impl::kFlagUnwrap;
  h.n = r.get<std::uint32_t>("frame count n");
  h.m = r.get<std::uint32_t>("dof count m");
  h.fdf = r.get<std::uint32_t>("FDF");
  h.nd = r.get<std::uint32_t>("nd");
  h.bits = r.get<std::uint8_t>("b");
  const std::uint8_t lut = r.get<std::uint8_t>("table mode");
  const std::uint16_t reserved = r.get<std::uint16_t>("reserved");
  h.skeleton_hash = r.get<std::uint64_t>("skeleton hash");
  h.fps = r.get<double>("fps");
  h.rqt = r.get<double>("rqt");
  h.alpha = r.get<double>("alpha");
  // Absurd values are refused before anything is sized from them.
  stream::check_counts(r, h.n, h.m, {kMaxFrames, kMaxDofs, 0});
  if (h.fdf > h.m) r.fail_at(16, fmt::format("FDF = {} exceeds m = {}", h.fdf, h.m));
  if (h.nd < 1 || h.nd > impl::kMaxSegmentRows) r.fail_at(20, fmt::format("absurd segment length nd = {}", h.nd));
  if (h.bits < kMinBits || h.bits > kMaxBits) r.fail_at(24, fmt::format("absurd b = {} (1..16)", h.bits));
  if (lut > 2) r.fail_at(25, fmt::format("unknown table mode {}", lut));
  h.lut = static_cast<TableMode>(lut);
  if (reserved != 0) r.fail_at(26, "reserved field is not zero");
  if (!(std::isfinite(h.fps) && h.fps > 0)) r.fail_at(36, fmt::format("bad fps {}", h.fps));
  if (!(std::isfinite(h.rqt) && h.rqt > 0)) r.fail_at(44, fmt::format("bad rqt {}", h.rqt));
  if (!(std::isfinite(h.alpha) && h.alpha >= 0)) r.fail_at(52, fmt::format("bad alpha {}", h.alpha));
  const std::size_t expected = file_bytes(h.shape());
  if (bytes.size() < expected)
    r.fail_at(bytes.size(), fmt::format("truncated: the header describes {} bytes, the file has {}", expected,
                                        bytes.size()));
  if (bytes.size() > expected)
    r.fail_at(expected, fmt::format("{} unexpected bytes after the end of the stream", bytes.size() - expected));
  if (h.ordered) {
    // A permutation of 0..m−1: every entry below m, none twice.
    h.order_offset = kHeaderFixedBytes + 4 * std::size_t{h.m};
    std::uint64_t seen[kMaxDofs / 64] = {};
    for (std::size_t j = 0; j < h.m; ++j) {
      const std::uint16_t c = load_le<std::uint16_t>(bytes.data() + h.order_offset + 2 * j);
      if (c >= h.m || (seen[c / 64] >> (c % 64) & 1))
        r.fail_at(h.order_offset + 2 * j,
                  fmt::format("column order entry {} is {}: not a permutation of 0..{}", j, c, h.m - 1));
      seen[c / 64] |= std::uint64_t{1} << (c % 64);
    }
  }
  if (verify) check_trailer(bytes, h, file);
  return h;
}

StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) {
  const Header h = read_header(bytes, file);
  StreamInfo info;
  info.codec = "bapindex";
  info.frames = h.n;
  info.dofs = h.m;
  info.fps = h.fps;
  info.skeleton_hash = h.skeleton_hash;
  return info;
}

void decode(std::span<const std::byte> bytes, MotionMatrix& X, const std::string& file, const DecodeOptions& o) {
  decode_impl<false>(bytes, X, file, o);
}

void decode_d(std::span<const std::byte> bytes, MotionMatrix& d, const std::string& file) {
  decode_impl<true>(bytes, d, file, DecodeOptions{});
}

std::size_t decode_working_bytes(std::span<const std::byte> bytes) {
  if (bytes.size() < kHeaderFixedBytes) return 0;
  const int bits = static_cast<int>(bytes[24]);
  return bits >= kMinBits && bits <= kMaxBits ? std::size_t{4} << bits : 0;
}

}  // namespace bap::bapindex
