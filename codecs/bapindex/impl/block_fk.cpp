// The block FK kernel (block_fk.h), built three times: the baseline ISA, AVX2 and AVX-512, chosen
// at run time. Plain loops over kFkLanes frames, which the compiler vectorises per target.
#include "codecs/bapindex/impl/block_fk.h"

#include "base/arch.h"

// The vector helpers below are always inlined, so the ABI of passing vectors never applies.
#pragma GCC diagnostic ignored "-Wpsabi"
#if BAP_ARCH_X86_64
#include "codecs/common/intrinsics.h"  // before the rest: its pragmas cover this file
#endif

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/error.h"

namespace bap::bapindex::impl {

namespace {

constexpr std::size_t L = kFkLanes;
constexpr double kDeg = M_PI / 180.0;

// W frames of one quantity, W the register width of the target (2 SSE2, 4 AVX2, 8 AVX-512):
// element by element the same IEEE operations whatever W is.
// (Spelled out: GCC drops vector_size on a type that depends on a template parameter.)
using V2 = double __attribute__((vector_size(16)));
using V4 = double __attribute__((vector_size(32)));
using V8 = double __attribute__((vector_size(64)));
using U2 = std::uint64_t __attribute__((vector_size(16)));
using U4 = std::uint64_t __attribute__((vector_size(32)));
using U8 = std::uint64_t __attribute__((vector_size(64)));
template <std::size_t W>
struct Lanes;
template <>
struct Lanes<2> {
  using V = V2;
  using U = U2;
};
template <>
struct Lanes<4> {
  using V = V4;
  using U = U4;
};
template <>
struct Lanes<8> {
  using V = V8;
  using U = U8;
};

#define BAP_INLINE [[gnu::always_inline]] inline

template <class V>
BAP_INLINE V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
BAP_INLINE void store(double* p, V v) {
  std::memcpy(p, &v, sizeof v);
}
// Built lane by lane in registers: a vector load of scalar stores would stall store forwarding.
template <class V>
BAP_INLINE V gather(const float* col, const std::uint32_t* row) {
  V v;
  for (std::size_t l = 0; l < sizeof(V) / sizeof(double); ++l) v[l] = static_cast<double>(col[row[l]]);
  return v;
}
template <class V>
BAP_INLINE V vsqrt(V v) {
  for (std::size_t l = 0; l < sizeof(V) / sizeof(double); ++l) v[l] = __builtin_sqrt(v[l]);
  return v;
}

// sin, cos of x degrees: x = 90q + r exactly (x is a float, so r = x − 90q is representable),
// then r in radians through fdlibm's __kernel_sin / __kernel_cos (|r| ≤ π/4), and the quadrant q
// mod 4 swaps and negates them.
template <class V, class U = typename Lanes<sizeof(V) / sizeof(double)>::U>
BAP_INLINE void sincos_lanes(V x, V& s, V& c) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  constexpr double kRound = 0x1.8p52;  // adding it rounds to an integer held in the low mantissa bits
  const V big = x * (1.0 / 90.0) + kRound;
  const U q = (U)big;
  const V r = (x - 90.0 * (big - kRound)) * kDeg;
  const V z = r * r, w = z * z;
  const V rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const V sr = r + z * r * (S1 + z * rs);
  const V rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const V hz = 0.5 * z, one_minus = 1.0 - hz;
  const V cr = one_minus + (((1.0 - one_minus) - hz) + z * rc);
  // q mod 4: odd swaps sin and cos; sin is negated for 2, 3 and cos for 1, 2.
  const U swap = 0 - (q & 1);
  const U sb = (U)sr, cb = (U)cr;
  const U so = ((sb & ~swap) | (cb & swap)) ^ ((q & 2) << 62);
  const U co = ((cb & ~swap) | (sb & swap)) ^ (((q + 1) & 2) << 62);
  s = (V)so;
  c = (V)co;
}

// A = A · R_axis(θ) on every lane: two columns change.
template <int I, int J, class V>
BAP_INLINE void rotate_pair(V* A, V s, V c) {
  for (int r = 0; r < 3; ++r) {
    const V x = A[3 * r + I], y = A[3 * r + J];
    A[3 * r + I] = c * x + s * y;
    A[3 * r + J] = -s * x + c * y;
  }
}

// w = R_axis(θ) · w on every lane, the same R as rotate_pair's.
template <int I, int J, class V>
BAP_INLINE void rotate_vector(V* w, V s, V c) {
  const V x = w[I], y = w[J];
  w[I] = c * x - s * y;
  w[J] = s * x + c * y;
}

// The AVX-512 loop's X̂ of one block by columns, [column][lane] in doubles: 8 × 8 float tiles
// transposed in registers, so each angle is one load instead of eight scalar loads and inserts
// (~15 % of that loop). Columns [first, m); the rows past the last frame repeat it (row[]).
#if !BAP_ARCH_X86_64
// Builds without AVX-512 run no 8-wide loop; run<W>'s discarded branch still names this.
inline void block_columns(const float* xhat, const std::uint32_t* row, std::size_t first, std::size_t m, double* out) {
  for (std::size_t c = first; c < m; ++c)
    for (std::size_t l = 0; l < L; ++l) out[c * L + l] = xhat[row[l] + c];
}
#else
__attribute__((target("avx512f,avx512vl"))) inline void block_columns(const float* xhat, const std::uint32_t* row,
                                                                       std::size_t first, std::size_t m, double* out) {
  for (std::size_t c = first; c < m; c += 8) {
    const std::size_t w = std::min<std::size_t>(8, m - c);
    const __mmask8 in = static_cast<__mmask8>((1u << w) - 1);  // no load past the row (nor the matrix)
    __m256 r[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm256_maskz_loadu_ps(in, xhat + row[l] + c);
    __m256 t[8], u[8];
    for (int l = 0; l < 8; l += 2) {
      t[l] = _mm256_unpacklo_ps(r[l], r[l + 1]);
      t[l + 1] = _mm256_unpackhi_ps(r[l], r[l + 1]);
    }
    for (int h = 0; h < 8; h += 4) {
      u[h] = _mm256_shuffle_ps(t[h], t[h + 2], 0x44);
      u[h + 1] = _mm256_shuffle_ps(t[h], t[h + 2], 0xEE);
      u[h + 2] = _mm256_shuffle_ps(t[h + 1], t[h + 3], 0x44);
      u[h + 3] = _mm256_shuffle_ps(t[h + 1], t[h + 3], 0xEE);
    }
    for (std::size_t k = 0; k < w; ++k) {  // column c + k: rows 0–3 from u[k % 4], 4–7 from u[4 + k % 4]
      const __m256 col = k < 4 ? _mm256_permute2f128_ps(u[k], u[4 + k], 0x20)
                               : _mm256_permute2f128_ps(u[k - 4], u[k], 0x31);
      _mm512_storeu_pd(out + (c + k) * L, _mm512_cvtps_pd(col));
    }
  }
}
#endif

// X̂ of a column on lanes [o, o + W): from block_columns' copy in the AVX-512 loop, else gathered.
template <class V>
BAP_INLINE V column(const float* xhat, const double* columns, std::uint32_t col, const std::uint32_t* row,
                    std::size_t o) {
  if constexpr (sizeof(V) == L * sizeof(double)) return load<V>(columns + col * L + o);
  else return gather<V>(xhat + col, row + o);
}

// sin, cos of bone b's k-th rotation on lanes [o, o + W): the original's when its column is exact.
template <class V>
BAP_INLINE void bone_angle(const FkBone& b, int k, std::size_t fdf, const double* original_sc, const float* xhat,
                           const double* columns, const std::uint32_t* row, std::size_t o, V& s, V& c) {
  if (b.rot_stream[k] < fdf) {
    const double* sc = original_sc + b.rot_col[k] * 2 * kFkLanes + o;
    s = load<V>(sc);
    c = load<V>(sc + kFkLanes);
  } else {
    sincos_lanes(column<V>(xhat, columns, b.rot_stream[k], row, o), s, c);
  }
}

// The frames of a block go W at a time; each lane keeps its own sum and maximum, so the result
// does not depend on W.
template <std::size_t W>
BAP_INLINE FkError run(const FkModel& M, const float* xhat, std::size_t fdf, double* work, const double** node,
                       double* columns) {
  using V = typename Lanes<W>::V;
  constexpr std::size_t H = L / W;
  const std::size_t J = M.bones.size(), m = M.m, n = M.n;
  constexpr std::size_t kBone = 12 * L;
  V sum[H] = {}, mx[H] = {};
  // The first X̂ column read: angles only ≥ fdf (the original's below), translations even below.
  std::size_t first_read = fdf;
  for (const FkBone& b : M.bones)
    if (b.needs_cols > fdf)
      for (int k = 0; k < b.translations; ++k) first_read = std::min<std::size_t>(first_read, b.tr_stream[k]);
  for (std::size_t blk = 0; blk < M.blocks; ++blk) {
    const double* orig = M.original.data() + blk * J * kBone;
    const double* osc = M.original_sc.data() + blk * m * 2 * L;
    std::uint32_t row[L];  // X̂ offset of each lane's frame (lanes past the end repeat the last)
    double valid[L];
    for (std::size_t l = 0; l < L; ++l) {
      const std::size_t f = blk * L + l;
      row[l] = static_cast<std::uint32_t>(std::min(f, n - 1) * m);
      valid[l] = f < n ? 1.0 : 0.0;
    }
    if constexpr (W == L) block_columns(xhat, row, first_read, m, columns);
    for (std::size_t b = 0; b < J; ++b) {
      const FkBone& bi = M.bones[b];
      if (bi.needs_cols <= fdf) {
        node[b] = orig + b * kBone;
        continue;
      }
      const double* P = bi.parent < 0 ? nullptr : node[bi.parent];
      double* out = work + b * kBone;
      for (std::size_t h = 0; h < H; ++h) {
        const std::size_t o = h * W;  // first lane
        V p[3];
        if (P && !bi.has_children) {
          // A leaf needs only p = p_parent + Q_parent·D·R_0···R_{r−1}·o: matrix-vector steps from
          // the right instead of the matrix products.
          V w[3] = {V{} + bi.o[0], V{} + bi.o[1], V{} + bi.o[2]};
          for (int k = bi.rotations; k-- > 0;) {
            V s, c;
            bone_angle(bi, k, fdf, osc, xhat, columns, row, o, s, c);
            switch (bi.rot_axis[k]) {
              case 0: rotate_vector<1, 2>(w, s, c); break;  // R_x
              case 1: rotate_vector<2, 0>(w, s, c); break;  // R_y
              default: rotate_vector<0, 1>(w, s, c); break; // R_z
            }
          }
          if (!bi.identity) {
            const V x = w[0], y = w[1], z = w[2];
            for (int r = 0; r < 3; ++r) w[r] = x * bi.D[3 * r] + y * bi.D[3 * r + 1] + z * bi.D[3 * r + 2];
          }
          for (int r = 0; r < 3; ++r)
            p[r] = load<V>(P + (9 + r) * L + o) + load<V>(P + 3 * r * L + o) * w[0] +
                   load<V>(P + (3 * r + 1) * L + o) * w[1] + load<V>(P + (3 * r + 2) * L + o) * w[2];
        } else {
          V A[9];
          if (!P) {
            for (int k = 0; k < 9; ++k) A[k] = V{} + bi.D[k];
          } else if (bi.identity) {
            for (int k = 0; k < 9; ++k) A[k] = load<V>(P + k * L + o);
          } else {
            V Pr[9];
            for (int k = 0; k < 9; ++k) Pr[k] = load<V>(P + k * L + o);
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c)
                A[3 * r + c] = Pr[3 * r] * bi.D[c] + Pr[3 * r + 1] * bi.D[3 + c] + Pr[3 * r + 2] * bi.D[6 + c];
          }
          for (int k = 0; k < bi.rotations; ++k) {
            V s, c;
            bone_angle(bi, k, fdf, osc, xhat, columns, row, o, s, c);
            switch (bi.rot_axis[k]) {
              case 0: rotate_pair<1, 2>(A, s, c); break;  // R_x
              case 1: rotate_pair<2, 0>(A, s, c); break;  // R_y
              default: rotate_pair<0, 1>(A, s, c); break; // R_z
            }
          }
          if (!P) {
            V t[3] = {};
            for (int k = 0; k < bi.translations; ++k) t[bi.tr_axis[k]] = column<V>(xhat, columns, bi.tr_stream[k], row, o);
            for (int r = 0; r < 3; ++r) p[r] = t[r] + M.root_position[r];
          } else {
            const double* pp = P + 9 * L + o;
            for (int r = 0; r < 3; ++r)
              p[r] = load<V>(pp + r * L) + A[3 * r] * bi.o[0] + A[3 * r + 1] * bi.o[1] + A[3 * r + 2] * bi.o[2];
          }
          if (bi.has_children) {
            for (int k = 0; k < 9; ++k) store(out + k * L + o, A[k]);
            for (int r = 0; r < 3; ++r) store(out + (9 + r) * L + o, p[r]);
          }
        }
        const double* po = orig + b * kBone + 9 * L + o;  // eq. 8's ‖p − p̂‖
        const V dx = load<V>(po) - p[0], dy = load<V>(po + L) - p[1], dz = load<V>(po + 2 * L) - p[2];
        const V e = vsqrt(dx * dx + dy * dy + dz * dz) * load<V>(valid + o);
        sum[h] += e;
        mx[h] = mx[h] < e ? e : mx[h];
      }
      node[b] = out;
    }
  }
  double sums[L], maxs[L];
  for (std::size_t h = 0; h < H; ++h) {
    store(sums + h * W, sum[h]);
    store(maxs + h * W, mx[h]);
  }
  FkError out;
  for (std::size_t l = 0; l < L; ++l) {
    out.sum += sums[l];
    out.max = std::max(out.max, maxs[l]);
  }
  return out;
}

// Two lanes: SSE2 on x86-64, NEON on aarch64 (the baseline ISA of each).
FkError run_baseline(const FkModel& M, const float* x, std::size_t fdf, double* w, const double** node) {
  return run<2>(M, x, fdf, w, node, nullptr);
}
#if BAP_ARCH_X86_64
__attribute__((target("avx2"))) FkError run_avx2(const FkModel& M, const float* x, std::size_t fdf, double* w,
                                                 const double** node) {
  return run<4>(M, x, fdf, w, node, nullptr);
}
// 512-bit vectors wanted: GCC spells it prefer-vector-width, clang min_vector_width.
#if defined(__clang__)
#define BAP_FK_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl"), min_vector_width(512)))
#else
#define BAP_FK_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl,prefer-vector-width=512")))
#endif
BAP_FK_AVX512 FkError run_avx512(
    const FkModel& M, const float* x, std::size_t fdf, double* w, const double** node, double* columns) {
  return run<8>(M, x, fdf, w, node, columns);
}

bool cpu_has_avx512_fk() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl") && cpu_has_avx2();
  return yes;
}
#else
bool cpu_has_avx512_fk() { return false; }
#endif

}  // namespace

bool fk_path_supported(DecoderPath p) {
  switch (p) {
    case DecoderPath::avx2: return cpu_has_avx2();
    case DecoderPath::avx512: return cpu_has_avx512_fk();
    case DecoderPath::neon: return cpu_has_neon();  // the baseline loop, which is NEON there
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return true;
}

DecoderPath resolve_fk_path(DecoderPath p) {
  if (p == DecoderPath::automatic)
    return cpu_has_avx512_fk() ? DecoderPath::avx512 : cpu_has_avx2() ? DecoderPath::avx2 : DecoderPath::scalar;
  if (!fk_path_supported(p))
    throw UsageError(fmt::format("bapindex: the {} FK loop needs {}, which this CPU lacks", decoder_path_name(p),
                                 p == DecoderPath::avx2 ? "AVX2" : p == DecoderPath::neon ? "an aarch64 build" : "AVX-512 F/DQ/VL"));
  return p;
}

FkError block_fk_error(const FkModel& model, const float* xhat, std::size_t fdf, DecoderPath path, FkScratch& scratch) {
  const std::size_t J = model.bones.size();
  scratch.work.resize(J * 12 * L);
  scratch.node.resize(J);
  double* work = scratch.work.data();
  const double** node = scratch.node.data();
  switch (resolve_fk_path(path)) {
#if BAP_ARCH_X86_64
    case DecoderPath::avx512:
      scratch.columns.resize(model.m * L);
      return run_avx512(model, xhat, fdf, work, node, scratch.columns.data());
    case DecoderPath::avx2: return run_avx2(model, xhat, fdf, work, node);
#endif
    default: break;  // scalar and neon: the baseline loop; a path this build lacks was refused above
  }
  return run_baseline(model, xhat, fdf, work, node);
}

void sincos_degrees(const double* deg, double* s, double* c) {
  using V = Lanes<L>::V;
  V vs, vc;
  sincos_lanes(load<V>(deg), vs, vc);
  store(s, vs);
  store(c, vc);
}

}  // namespace bap::bapindex::impl
