// AVX-512 VBMI decoder loop for b ≤ 8: a row's 64 indices sit in one zmm of bytes, and the table
// is held as four byte planes (byte p of every entry), so each plane is one byte permute:
// vpermb for b ≤ 6, vpermi2b for b = 7, two vpermi2b and a blend on bit 7 for b = 8. Two rounds
// of shuffles (byte unpacks or two-source permutes, then word unpacks) put the four planes back
// together as 4 × 16 floats, which are added to the running sum held in registers. Packed indices are unpacked by vpermb (gather each qword's bytes) and
// vpmultishiftqb (shift each index to its byte). b > 8 goes to the AVX2 loop. When verifying, the
// stream's XXH3 runs beside the rows, a stripe per row (StripeHash).
#include "codecs/common/intrinsics.h"  // first: its pragmas cover this file

#include <algorithm>
#include <array>
#include <cstring>
#include <type_traits>
#include <utility>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/common/xxh3_stripes.h"

namespace bap::bapindex::impl {

namespace {

#define BAP_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512vbmi")))

// PipelinedColumnGroup's way to column order: the unpacks leave float k, lane L, element e holding
// the index at byte 16L + 4k + e; this permute of the indices puts column 16k + 4L + e there, so
// the four vectors come out in column order.
constexpr std::array<std::uint8_t, 64> column_order() {
  std::array<std::uint8_t, 64> c{};
  for (int pos = 0; pos < 64; ++pos) {
    const int L = pos / 16, k = (pos % 16) / 4, e = pos % 4;
    c[static_cast<std::size_t>(pos)] = static_cast<std::uint8_t>(16 * k + 4 * L + e);
  }
  return c;
}
alignas(64) constexpr std::array<std::uint8_t, 64> kColumnOrder = column_order();

// The other way to column order (ColumnGroup): the lookups take the indices as loaded, and two-source
// byte permutes pair planes 0 and 1 (and 2 and 3) of 32 columns into words, placed so that the
// word unpacks after them give columns in order: lane L holds columns c0 + 4L .. c0 + 4L + 3 in its
// low four words and c0 + 16 + 4L .. c0 + 16 + 4L + 3 in its high four, for c0 = 0 or 32. Four
// permutes instead of a permute and four byte unpacks, and none before the lookups.
constexpr std::array<std::uint8_t, 64> word_pairs(int c0) {
  std::array<std::uint8_t, 64> c{};
  for (int pos = 0; pos < 64; ++pos) {
    const int L = pos / 16, w = (pos % 16) / 2, plane = pos % 2;  // plane 0: first source, 1: second
    const int col = c0 + (w < 4 ? 4 * L + w : 16 + 4 * L + w - 4);
    c[static_cast<std::size_t>(pos)] = static_cast<std::uint8_t>(64 * plane + col);
  }
  return c;
}
alignas(64) constexpr std::array<std::uint8_t, 64> kWordPairsLow = word_pairs(0);
alignas(64) constexpr std::array<std::uint8_t, 64> kWordPairsHigh = word_pairs(32);

// Byte permute and shift controls that unpack 64 b-bit indices starting at bit `off` (0..7) of a
// 64-byte load: qword q gathers the 8 bytes from the one holding index 8q's first bit, and byte
// t of it shifts that index's first bit down to bit 0.
struct PackedControls {
  alignas(64) std::uint8_t perm[8][64];
  alignas(64) std::uint8_t shift[8][64];
  PackedControls() = default;
  explicit PackedControls(int b) {
    for (int off = 0; off < 8; ++off)
      for (int q = 0; q < 8; ++q) {
        const int B = (off + 8 * q * b) >> 3;
        for (int t = 0; t < 8; ++t) {
          perm[off][8 * q + t] = static_cast<std::uint8_t>(B + t);
          shift[off][8 * q + t] = static_cast<std::uint8_t>(off + (8 * q + t) * b - 8 * B);
        }
      }
  }
};

enum class Lookup { one, pair, two_pairs };  // b ≤ 6, b = 7, b = 8

template <Lookup K>
BAP_AVX512 inline __m512i plane(__m512i ix, __m512i t0, __m512i t1, __m512i t2, __m512i t3, __mmask64 high) {
  if constexpr (K == Lookup::one) {
    (void)t1, (void)t2, (void)t3, (void)high;
    return _mm512_permutexvar_epi8(ix, t0);
  } else if constexpr (K == Lookup::pair) {
    (void)t2, (void)t3, (void)high;
    return _mm512_permutex2var_epi8(t0, ix, t1);
  } else {
    return _mm512_mask_blend_epi8(high, _mm512_permutex2var_epi8(t0, ix, t1), _mm512_permutex2var_epi8(t2, ix, t3));
  }
}

// The stream's XXH3 (codecs/common/xxh3_stripes.h) carried in registers through the row loop: one
// stripe per row (a load, a xor, a shift, a multiply and two adds, on ports the lookups leave idle),
// so verifying the input costs little where hashing it first costs a pass over the stream. Rows
// go 16 at a time with a block of 16 stripes, so each stripe's key offset is a constant; a stream
// with more blocks than 16-row groups runs the extra blocks whole as soon as they are due.
struct StripeHash {
  __m512i acc, pending;
  const std::byte* data;
  std::size_t next, stripes, blocks_left;  // blocks_left: XXH3's whole blocks of 16 stripes not yet run
  const std::uint8_t* secret;
  const std::uint8_t (*keys)[64];

  // Stripe j's 64 key bytes (secret + 8j), copied once to aligned rows: loaded from the secret itself
  // 14 of 16 would straddle two cache lines.
  static const std::uint8_t (*stripe_keys())[64] {
    struct Keys {
      alignas(64) std::uint8_t k[Xxh3Stripes::kStripesPerBlock][64];
    };
    static const Keys keys = [] {
      Keys c;
      for (std::size_t j = 0; j < Xxh3Stripes::kStripesPerBlock; ++j) std::memcpy(c.k[j], Xxh3Stripes::secret() + 8 * j, 64);
      return c;
    }();
    return keys.k;
  }

  BAP_AVX512 StripeHash()
      : acc(_mm512_setzero_si512()), pending(_mm512_setzero_si512()), data(nullptr), next(0), stripes(0), blocks_left(0),
        secret(nullptr), keys(nullptr) {}
  BAP_AVX512 explicit StripeHash(const Xxh3Stripes& h)
      : acc(_mm512_load_si512(h.acc)), pending(_mm512_load_si512(h.pending)), data(h.data), next(h.next),
        stripes(h.stripes), blocks_left(h.stripes / Xxh3Stripes::kStripesPerBlock - h.next / Xxh3Stripes::kStripesPerBlock),
        secret(Xxh3Stripes::secret()), keys(stripe_keys()) {}
  BAP_AVX512 void save(Xxh3Stripes& h) const {
    _mm512_store_si512(h.acc, acc);
    _mm512_store_si512(h.pending, pending);
    h.next = next;
  }
  // XXH3_accumulate_512 on stripe next + j of a block, the swap of the input words deferred to the
  // block's end (`pending`).
  BAP_AVX512 __attribute__((always_inline)) void stripe(std::size_t j) {
    __m512i d = _mm512_loadu_si512(data + (next + j) * Xxh3Stripes::kStripeBytes);
    // One load into a register: left to itself GCC folds it into both the xor and the add, two
    // loads of a stripe that straddles cache lines wherever the stream is not 64-byte aligned.
    asm("" : "+v"(d));
    const __m512i dk = _mm512_xor_si512(d, _mm512_load_si512(keys[j]));
    acc = _mm512_add_epi64(acc, _mm512_mul_epu32(dk, _mm512_srli_epi64(dk, 32)));
    pending = _mm512_add_epi64(pending, d);
    // Each stripe's sums made here: left free, GCC reassociates a block's 16 adds into a tree and
    // keeps the 16 products alive across the rows, which spills them to the stack.
    asm("" : "+v"(acc), "+v"(pending));
  }
  // After a block's 16 stripes: XXH3_scrambleAcc, acc = (acc ^ acc >> 47 ^ key) · PRIME32_1.
  BAP_AVX512 __attribute__((always_inline)) void end_block() {
    next += Xxh3Stripes::kStripesPerBlock;
    --blocks_left;
    acc = _mm512_add_epi64(acc, _mm512_shuffle_epi32(pending, _MM_PERM_BADC));
    pending = _mm512_setzero_si512();
    const __m512i x = _mm512_xor_si512(_mm512_xor_si512(acc, _mm512_srli_epi64(acc, 47)),
                                       _mm512_loadu_si512(secret + Xxh3Stripes::kScrambleSecret));
    const __m512i prime = _mm512_set1_epi32(static_cast<int>(0x9E3779B1u));  // XXH_PRIME32_1
    acc = _mm512_add_epi64(_mm512_mul_epu32(x, prime),
                           _mm512_slli_epi64(_mm512_mul_epu32(_mm512_srli_epi64(x, 32), prime), 32));
  }
  BAP_AVX512 __attribute__((always_inline)) void block() {
    for (std::size_t j = 0; j < Xxh3Stripes::kStripesPerBlock; ++j) stripe(j);
    end_block();
  }
  // The rest after the last row: whole blocks, then the last block's stripes (digest() adds XXH3's
  // final stripe and merges).
  BAP_AVX512 void finish() {
    while (blocks_left > 0) block();
    for (std::size_t j = 0; next + j < stripes; ++j) stripe(j);
    next = stripes;
  }
};

// Row r's float columns, X itself.
BAP_AVX512 inline void copy_floats(const std::byte* f, float* x, std::size_t fdf) {
  for (std::size_t c = 0; c < fdf; c += 16) {
    const __mmask16 kf = static_cast<__mmask16>(fdf - c >= 16 ? 0xffffu : (1u << (fdf - c)) - 1);
    _mm512_mask_storeu_ps(x + c, kf, _mm512_maskz_loadu_ps(kf, f + 4 * c));
  }
}

// The table as byte planes in registers: T[p][q] = byte p of entries 64q..64q + 63 (entries past
// 2^b are 0, never chosen). Built in registers (a byte permute per 16 entries, then a transpose of
// 128-bit lanes): going through memory would stall on store forwarding, at every call.
template <Lookup K>
struct Planes {
  __m512i T[4][4];
  BAP_AVX512 explicit Planes(const std::byte* table, int b) {
    const std::size_t K_entries = std::size_t{1} << b;
    constexpr std::size_t groups = K == Lookup::one ? 1 : K == Lookup::pair ? 2 : 4;  // of 64 entries
    // Within 16 entries: byte 16p + e = byte p of entry e.
    const __m512i by_plane = _mm512_set_epi32(0x3f3b3733, 0x2f2b2723, 0x1f1b1713, 0x0f0b0703, 0x3e3a3632, 0x2e2a2622,
                                              0x1e1a1612, 0x0e0a0602, 0x3d393531, 0x2d292521, 0x1d191511, 0x0d090501,
                                              0x3c383430, 0x2c282420, 0x1c181410, 0x0c080400);
    for (std::size_t q = 0; q < 4; ++q) {
      if (q >= groups) {
        for (int p = 0; p < 4; ++p) T[p][q] = _mm512_setzero_si512();
        continue;
      }
      __m512i B[4];
      for (std::size_t i = 0; i < 4; ++i) {
        const std::size_t t = 64 * q + 16 * i;
        const std::size_t live = t < K_entries ? std::min<std::size_t>(16, K_entries - t) : 0;
        const __m512i v = _mm512_maskz_loadu_epi32(static_cast<__mmask16>((1u << live) - 1), table + 4 * t);
        B[i] = _mm512_permutexvar_epi8(by_plane, v);  // lane p: byte p of these 16 entries
      }
      const __m512i t0 = _mm512_shuffle_i64x2(B[0], B[1], _MM_SHUFFLE(1, 0, 1, 0));
      const __m512i t1 = _mm512_shuffle_i64x2(B[0], B[1], _MM_SHUFFLE(3, 2, 3, 2));
      const __m512i t2 = _mm512_shuffle_i64x2(B[2], B[3], _MM_SHUFFLE(1, 0, 1, 0));
      const __m512i t3 = _mm512_shuffle_i64x2(B[2], B[3], _MM_SHUFFLE(3, 2, 3, 2));
      T[0][q] = _mm512_shuffle_i64x2(t0, t2, _MM_SHUFFLE(2, 0, 2, 0));
      T[1][q] = _mm512_shuffle_i64x2(t0, t2, _MM_SHUFFLE(3, 1, 3, 1));
      T[2][q] = _mm512_shuffle_i64x2(t1, t3, _MM_SHUFFLE(2, 0, 2, 0));
      T[3][q] = _mm512_shuffle_i64x2(t1, t3, _MM_SHUFFLE(3, 1, 3, 1));
    }
  }
};

// Byte permute and shift controls per b, built once per process (b ≤ 7): 1 KiB each, too costly to
// redo per segment.
const PackedControls& packed_controls(int b) {
  static const std::array<PackedControls, 8> controls = [] {
    std::array<PackedControls, 8> c{};
    for (int bits = 1; bits < 8; ++bits) c[static_cast<std::size_t>(bits)] = PackedControls(bits);
    return c;
  }();
  return controls[static_cast<std::size_t>(b & 7)];
}

// The rows of one group of up to 64 index columns [c0, c0 + nc) (the float columns are copied
// before, segment()). Everything the loop reads is a member, kept in registers once inlined: the
// output stores may alias any byte, so fields read through `a` would be reloaded every row. Column
// order by kWordPairs*: beside the hash this row is 3–8 % faster than with kColumnOrder's permute
// before the lookups (in the pipelined loop without the hash it is slower, README "BAP-Indexing
// decoder loops").
template <Lookup K, bool Packed>
struct ColumnGroup {
  const Planes<K>& P;
  const int b;
  const std::size_t m, fdf, w, c0, nc;
  const __mmask64 live;
  const __m512i pairs_low, pairs_high, mask;
  const PackedControls& ctl;
  const std::byte* ip;
  float* x;
  __mmask16 ks[4];
  __m512 acc[4];
  __m512i seen;

  BAP_AVX512 __attribute__((always_inline)) ColumnGroup(const SegmentArgs& a, const Planes<K>& planes, std::size_t c0_,
                                                        __m512i seen_)
      : P(planes), b(a.bits), m(a.m), fdf(a.fdf), w(a.m - a.fdf), c0(c0_), nc(std::min<std::size_t>(64, w - c0_)),
        live(nc == 64 ? ~__mmask64{0} : (__mmask64{1} << nc) - 1), pairs_low(_mm512_load_si512(kWordPairsLow.data())),
        pairs_high(_mm512_load_si512(kWordPairsHigh.data())), mask(_mm512_set1_epi8(static_cast<char>((1u << a.bits) - 1))),
        ctl(packed_controls(a.bits)), ip(a.indices + (Packed ? 0 : c0_)), x(a.out + a.fdf + c0_), seen(seen_) {
    for (int k = 0; k < 4; ++k) {
      ks[k] = static_cast<__mmask16>(live >> (16 * k));
      acc[k] = _mm512_maskz_loadu_ps(ks[k], a.prev + fdf + c0 + 16 * k);
    }
  }

  BAP_AVX512 __attribute__((always_inline)) void row(std::size_t r) {
    __m512i raw;
    if constexpr (Packed) {
      const std::size_t s = (r * w + c0) * static_cast<std::size_t>(b), off = s & 7;
      const std::size_t nbytes = (off + nc * static_cast<std::size_t>(b) + 7) >> 3;
      const __mmask64 kb = nbytes >= 64 ? ~__mmask64{0} : (__mmask64{1} << nbytes) - 1;
      const __m512i bytes = _mm512_maskz_loadu_epi8(kb, ip + (s >> 3));
      raw = _mm512_and_si512(mask, _mm512_multishift_epi64_epi8(_mm512_load_si512(ctl.shift[off]),
                                                                _mm512_permutexvar_epi8(_mm512_load_si512(ctl.perm[off]), bytes)));
    } else {
      raw = _mm512_maskz_loadu_epi8(live, ip);
      ip += w;
      // b = 8 cannot overflow a byte and needs no mask; below it an index ≥ 2^b is seen (and
      // reported after the segment) and kept inside the table.
      if constexpr (K != Lookup::two_pairs) {
        seen = _mm512_or_si512(seen, raw);
        raw = _mm512_and_si512(raw, mask);
      }
    }
    const __mmask64 high = _mm512_movepi8_mask(raw);
    const __m512i p0 = plane<K>(raw, P.T[0][0], P.T[0][1], P.T[0][2], P.T[0][3], high);
    const __m512i p1 = plane<K>(raw, P.T[1][0], P.T[1][1], P.T[1][2], P.T[1][3], high);
    const __m512i p2 = plane<K>(raw, P.T[2][0], P.T[2][1], P.T[2][2], P.T[2][3], high);
    const __m512i p3 = plane<K>(raw, P.T[3][0], P.T[3][1], P.T[3][2], P.T[3][3], high);
    const __m512i w01_low = _mm512_permutex2var_epi8(p0, pairs_low, p1);
    const __m512i w01_high = _mm512_permutex2var_epi8(p0, pairs_high, p1);
    const __m512i w23_low = _mm512_permutex2var_epi8(p2, pairs_low, p3);
    const __m512i w23_high = _mm512_permutex2var_epi8(p2, pairs_high, p3);
    acc[0] = _mm512_add_ps(acc[0], _mm512_castsi512_ps(_mm512_unpacklo_epi16(w01_low, w23_low)));
    acc[1] = _mm512_add_ps(acc[1], _mm512_castsi512_ps(_mm512_unpackhi_epi16(w01_low, w23_low)));
    acc[2] = _mm512_add_ps(acc[2], _mm512_castsi512_ps(_mm512_unpacklo_epi16(w01_high, w23_high)));
    acc[3] = _mm512_add_ps(acc[3], _mm512_castsi512_ps(_mm512_unpackhi_epi16(w01_high, w23_high)));
    for (int k = 0; k < 4; ++k) _mm512_mask_storeu_ps(x + 16 * k, ks[k], acc[k]);
    x += m;
  }
};

// ColumnGroup software-pipelined, for the loop without the hash: rows are independent until their
// adds, so a row's index bytes are loaded kLoadAhead rows before its lookups and put in column
// order one row before. Otherwise each row's chain (load → permute → lookups → unpacks → add) is so
// long that too few rows are in flight to keep the shuffle units busy (about 10 % of the loop on
// Zen 5, README "BAP-Indexing decoder loops"). Loads past the last row have an empty mask: they
// read nothing. Beside the hash it runs out of registers at b = 8 (16 of them hold the table): the
// compiler then reads table registers back as permute memory operands, about three times slower
// than the register form on Zen 5, and every pipelined variant measured there was slower than
// ColumnGroup's plain row.
template <Lookup K, bool Packed>
struct PipelinedColumnGroup {
  static constexpr std::size_t kLoadAhead = 3;
  const Planes<K>& P;
  const int b;
  const std::size_t m, fdf, w, c0, nc, rows;
  const __mmask64 live;
  const __m512i order, mask;
  const PackedControls& ctl;
  const std::byte* const ip;
  float* x;
  __mmask16 ks[4];
  __m512 acc[4];
  __m512i seen;
  __m512i ahead[kLoadAhead];  // before row r: the bytes of rows r + 1 .. r + kLoadAhead
  __m512i next_ix;            // before row r: row r's indices in column order

  BAP_AVX512 __attribute__((always_inline)) PipelinedColumnGroup(const SegmentArgs& a, const Planes<K>& planes,
                                                                 std::size_t c0_, __m512i seen_)
      : P(planes), b(a.bits), m(a.m), fdf(a.fdf), w(a.m - a.fdf), c0(c0_), nc(std::min<std::size_t>(64, w - c0_)),
        rows(a.rows), live(nc == 64 ? ~__mmask64{0} : (__mmask64{1} << nc) - 1),
        order(_mm512_load_si512(kColumnOrder.data())), mask(_mm512_set1_epi8(static_cast<char>((1u << a.bits) - 1))),
        ctl(packed_controls(a.bits)), ip(a.indices + (Packed ? 0 : c0_)), x(a.out + a.fdf + c0_), seen(seen_) {
    for (int k = 0; k < 4; ++k) {
      ks[k] = static_cast<__mmask16>(live >> (16 * k));
      acc[k] = _mm512_maskz_loadu_ps(ks[k], a.prev + fdf + c0 + 16 * k);
    }
    next_ix = in_column_order(load_row(0), 0);
    for (std::size_t i = 0; i < kLoadAhead; ++i) ahead[i] = load_row(i + 1);
  }

  // Row q's index bytes as loaded (none past the last row: an empty mask at the segment's start).
  // Branch-free: a branch here is one more taken jump per row.
  BAP_AVX512 __attribute__((always_inline)) __m512i load_row(std::size_t q) const {
    const std::uint64_t in = std::uint64_t{0} - static_cast<std::uint64_t>(q < rows);  // all ones or zero
    if constexpr (Packed) {
      const std::size_t s = (q * w + c0) * static_cast<std::size_t>(b), off = s & 7;
      const std::size_t nbytes = (off + nc * static_cast<std::size_t>(b) + 7) >> 3;
      const __mmask64 kb = nbytes >= 64 ? ~__mmask64{0} : (__mmask64{1} << nbytes) - 1;
      return _mm512_maskz_loadu_epi8(kb & in, ip + ((s >> 3) & in));
    } else {
      return _mm512_maskz_loadu_epi8(live & in, ip + ((q * w) & in));
    }
  }

  // Row q's indices, unpacked (packed layout) or masked to b bits, in the unpacks' column order.
  BAP_AVX512 __attribute__((always_inline)) __m512i in_column_order(__m512i bytes, std::size_t q) {
    __m512i raw;
    if constexpr (Packed) {
      const std::size_t off = ((q * w + c0) * static_cast<std::size_t>(b)) & 7;
      raw = _mm512_and_si512(mask, _mm512_multishift_epi64_epi8(_mm512_load_si512(ctl.shift[off]),
                                                                _mm512_permutexvar_epi8(_mm512_load_si512(ctl.perm[off]), bytes)));
    } else {
      raw = bytes;
      // b = 8 cannot overflow a byte and needs no mask; below it an index ≥ 2^b is seen (and
      // reported after the segment) and kept inside the table.
      if constexpr (K != Lookup::two_pairs) {
        seen = _mm512_or_si512(seen, raw);
        raw = _mm512_and_si512(raw, mask);
      }
    }
    return _mm512_permutexvar_epi8(order, raw);
  }

  // Row r; rows must come in order 0, 1, 2, ...
  BAP_AVX512 __attribute__((always_inline)) void row(std::size_t r) {
    const __m512i ix = next_ix;
    next_ix = in_column_order(ahead[0], r + 1);
    for (std::size_t i = 0; i + 1 < kLoadAhead; ++i) ahead[i] = ahead[i + 1];
    ahead[kLoadAhead - 1] = load_row(r + 1 + kLoadAhead);
    const __mmask64 high = _mm512_movepi8_mask(ix);
    const __m512i p0 = plane<K>(ix, P.T[0][0], P.T[0][1], P.T[0][2], P.T[0][3], high);
    const __m512i p1 = plane<K>(ix, P.T[1][0], P.T[1][1], P.T[1][2], P.T[1][3], high);
    const __m512i p2 = plane<K>(ix, P.T[2][0], P.T[2][1], P.T[2][2], P.T[2][3], high);
    const __m512i p3 = plane<K>(ix, P.T[3][0], P.T[3][1], P.T[3][2], P.T[3][3], high);
    const __m512i lo01 = _mm512_unpacklo_epi8(p0, p1), hi01 = _mm512_unpackhi_epi8(p0, p1);
    const __m512i lo23 = _mm512_unpacklo_epi8(p2, p3), hi23 = _mm512_unpackhi_epi8(p2, p3);
    acc[0] = _mm512_add_ps(acc[0], _mm512_castsi512_ps(_mm512_unpacklo_epi16(lo01, lo23)));
    acc[1] = _mm512_add_ps(acc[1], _mm512_castsi512_ps(_mm512_unpackhi_epi16(lo01, lo23)));
    acc[2] = _mm512_add_ps(acc[2], _mm512_castsi512_ps(_mm512_unpacklo_epi16(hi01, hi23)));
    acc[3] = _mm512_add_ps(acc[3], _mm512_castsi512_ps(_mm512_unpackhi_epi16(hi01, hi23)));
    for (int k = 0; k < 4; ++k) _mm512_mask_storeu_ps(x + 16 * k, ks[k], acc[k]);
    x += m;
  }
};

// Rows r.. with stripes j.. of a hash block, one each, unrolled so each key offset is a constant.
template <typename Group, std::size_t... J>
BAP_AVX512 __attribute__((always_inline)) inline void rows_with_stripes(Group& g, StripeHash& h, std::size_t r,
                                                                        std::size_t j, std::index_sequence<J...>) {
  ((g.row(r + J), h.stripe(j + J)), ...);
}

// Rows unrolled per call of rows_with_stripes: a whole block; sanitizer builds take 2, as clang's
// ASan build of 16 takes minutes for this one file.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kUnrolledRows = 2;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr std::size_t kUnrolledRows = 2;
#else
constexpr std::size_t kUnrolledRows = Xxh3Stripes::kStripesPerBlock;
#endif
#else
constexpr std::size_t kUnrolledRows = Xxh3Stripes::kStripesPerBlock;
#endif

template <Lookup K, bool Packed, bool Hashing>
BAP_AVX512 __attribute__((always_inline)) inline __m512i column_group(const SegmentArgs& a, const Planes<K>& P,
                                                                      std::size_t c0, StripeHash* hash, __m512i seen) {
  std::conditional_t<Hashing, ColumnGroup<K, Packed>, PipelinedColumnGroup<K, Packed>> g(a, P, c0, seen);
  const std::size_t rows = a.rows;
  std::size_t r = 0;
  if constexpr (Hashing) {
    // A copy whose address never escapes, so it lives in registers: through `hash`, every output
    // store (which may alias anything) would force the accumulators out to memory and back.
    StripeHash h = *hash;
    constexpr std::size_t G = Xxh3Stripes::kStripesPerBlock;  // rows per block
    for (; r + G <= rows && h.blocks_left > 0; r += G) {
      for (std::size_t j = 0; j < G; j += kUnrolledRows)
        rows_with_stripes(g, h, r + j, j, std::make_index_sequence<kUnrolledRows>{});
      h.end_block();
      // More blocks than 16-row groups left (this segment's and the later ones'): catch up here.
      const std::size_t groups_after = (rows - r - G + a.hash_rows_after) / G;
      while (h.blocks_left > groups_after) h.block();
    }
    *hash = h;
  }
  for (; r < rows; ++r) g.row(r);
  return g.seen;
}

template <Lookup K, bool Packed, bool Hash>
BAP_AVX512 std::uint32_t segment(const SegmentArgs& a) {
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf;
  const Planes<K> P(a.table, a.bits);
  alignas(64) StripeHash hash = Hash ? StripeHash(*a.hash) : StripeHash{};
  StripeHash* const h = Hash ? &hash : nullptr;
  __m512i seen = _mm512_setzero_si512();
  // The float columns in a pass of their own: inside the row loop their branch and pointers cost
  // general registers, which the compiler then finds by spilling the loop's pointers to the stack.
  for (std::size_t r = 0; r < a.rows && fdf > 0; ++r) copy_floats(a.floats + r * fdf * 4, a.out + r * m, fdf);
  for (std::size_t c0 = 0; c0 < w; c0 += 64)
    seen = Hash && c0 == 0 ? column_group<K, Packed, Hash>(a, P, c0, h, seen)
                           : column_group<K, Packed, false>(a, P, c0, nullptr, seen);
  if constexpr (Hash) {
    if (a.hash_finish) hash.finish();
    hash.save(*a.hash);
  }
  const std::uint32_t v = static_cast<std::uint32_t>(_mm512_reduce_or_epi32(seen));
  return (v | v >> 8 | v >> 16 | v >> 24) & 0xffu;
}

template <bool Packed, bool Hash>
std::uint32_t by_bits(const SegmentArgs& a) {
  if (a.bits <= 6) return segment<Lookup::one, Packed, Hash>(a);
  if (a.bits == 7) return segment<Lookup::pair, Packed, Hash>(a);
  return segment<Lookup::two_pairs, Packed, Hash>(a);
}

template <bool Hash>
std::uint32_t by_layout(const SegmentArgs& a) {
  // b = 8 packed is the byte layout bit for bit.
  if (a.layout == Layout::packed && a.bits < 8) return by_bits<true, Hash>(a);
  return by_bits<false, Hash>(a);
}

}  // namespace

// The decoder's test (decode.cpp, check_table): |x| ≥ 0x7f800000 exactly when |x| + 2^23 reaches
// bit 31. Lanes past 2^b (b < 4) load as 0, which never does.
BAP_AVX512 bool table_has_nonfinite_avx512(const std::byte* table, int bits) {
  const std::size_t entries = std::size_t{1} << bits;
  const __m512i magnitude = _mm512_set1_epi32(0x7fffffff), exponent_carry = _mm512_set1_epi32(0x00800000);
  __m512i sums = _mm512_setzero_si512();
  for (std::size_t t = 0; t < entries; t += 16) {
    const __mmask16 live = static_cast<__mmask16>(entries - t >= 16 ? 0xffffu : (1u << (entries - t)) - 1);
    const __m512i v = _mm512_maskz_loadu_epi32(live, table + 4 * t);
    sums = _mm512_or_si512(sums, _mm512_add_epi32(_mm512_and_si512(v, magnitude), exponent_carry));
  }
  return _mm512_test_epi32_mask(sums, _mm512_set1_epi32(static_cast<int>(0x80000000u))) != 0;
}

#ifdef BAPBENCH_SLOW_DECODE_FOR_GATE_TEST
// Test builds only (CMake -DBAPBENCH_SLOW_DECODE_FOR_GATE_TEST=ON): a fixed chain of dependent multiplies
// per decoded row, so that scripts/ci-duet can be shown to catch a slowdown of the loop valgrind cannot run.
[[gnu::noinline]] static void gate_test_work(std::size_t rows) {
  std::uint64_t x = rows | 1;
  for (std::size_t r = 0; r < rows * BAPBENCH_SLOW_DECODE_FOR_GATE_TEST; ++r) {
    x *= 0x9E3779B97F4A7C15ull;
    asm volatile("" : "+r"(x));
  }
}
#endif

std::uint32_t decode_segment_avx512(const SegmentArgs& a) {
#ifdef BAPBENCH_SLOW_DECODE_FOR_GATE_TEST
  gate_test_work(a.rows);
#endif
  if (a.bits > 8 || a.layout == Layout::u16) return decode_segment_avx2(a);  // leaves a.hash to the caller
  return a.hash ? by_layout<true>(a) : by_layout<false>(a);
}

}  // namespace bap::bapindex::impl
