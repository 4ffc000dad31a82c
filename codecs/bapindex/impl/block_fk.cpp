// The block FK kernel (block_fk.h), built three times: the baseline ISA, AVX2 and AVX-512, chosen
// at run time. Plain loops over kFkLanes frames, which the compiler vectorises per target.
#include "codecs/bapindex/impl/block_fk.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/common/error.h"

namespace bap::bapindex::impl {

namespace {

constexpr std::size_t L = kFkLanes;
constexpr double kDeg = M_PI / 180.0;

#define BAP_INLINE [[gnu::always_inline]] inline

// sin, cos of x degrees: x = 90q + r exactly (x is a float, so r = x − 90q is representable),
// then r in radians through fdlibm's __kernel_sin / __kernel_cos (|r| ≤ π/4), and the quadrant q
// mod 4 swaps and negates them.
BAP_INLINE void sincos_lanes(const double* x, double* s, double* c) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  constexpr double kRound = 0x1.8p52;  // adding it rounds to an integer held in the low mantissa bits
  for (std::size_t l = 0; l < L; ++l) {
    const double big = x[l] * (1.0 / 90.0) + kRound;
    const std::uint64_t q = std::bit_cast<std::uint64_t>(big);
    const double r = (x[l] - 90.0 * (big - kRound)) * kDeg;
    const double z = r * r, w = z * z;
    const double rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    const double sr = r + z * r * (S1 + z * rs);
    const double rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, one_minus = 1.0 - hz;
    const double cr = one_minus + (((1.0 - one_minus) - hz) + z * rc);
    // q mod 4: odd swaps sin and cos; sin is negated for 2, 3 and cos for 1, 2.
    const std::uint64_t swap = 0 - (q & 1);
    const std::uint64_t sb = std::bit_cast<std::uint64_t>(sr), cb = std::bit_cast<std::uint64_t>(cr);
    const std::uint64_t so = (sb & ~swap) | (cb & swap), co = (cb & ~swap) | (sb & swap);
    s[l] = std::bit_cast<double>(so ^ ((q & 2) << 62));
    c[l] = std::bit_cast<double>(co ^ (((q + 1) & 2) << 62));
  }
}

// A = A · R_axis(θ) on every lane (row-major 3×3 per lane, [9][L]): two columns change.
template <int I, int J>
BAP_INLINE void rotate_pair(double* A, const double* s, const double* c) {
  for (int r = 0; r < 3; ++r) {
    double* ai = A + (3 * r + I) * L;
    double* aj = A + (3 * r + J) * L;
    for (std::size_t l = 0; l < L; ++l) {
      const double x = ai[l], y = aj[l];
      ai[l] = c[l] * x + s[l] * y;
      aj[l] = -s[l] * x + c[l] * y;
    }
  }
}

BAP_INLINE FkError run(const FkModel& M, const float* xhat, std::size_t fdf, double* work, const double** node) {
  const std::size_t J = M.bones.size(), m = M.m, n = M.n;
  constexpr std::size_t kBone = 12 * L;
  double sum[L] = {}, mx[L] = {};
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
    for (std::size_t b = 0; b < J; ++b) {
      const FkBone& bi = M.bones[b];
      if (bi.needs_cols <= fdf) {
        node[b] = orig + b * kBone;
        continue;
      }
      double* A = work + b * kBone;
      double* p = A + 9 * L;
      if (bi.parent < 0) {
        for (std::size_t k = 0; k < 9; ++k)
          for (std::size_t l = 0; l < L; ++l) A[k * L + l] = bi.D[k];
      } else {
        const double* P = node[bi.parent];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            const double d0 = bi.D[c], d1 = bi.D[3 + c], d2 = bi.D[6 + c];
            const double *p0 = P + (3 * r) * L, *p1 = p0 + L, *p2 = p1 + L;
            double* out = A + (3 * r + c) * L;
            for (std::size_t l = 0; l < L; ++l) out[l] = p0[l] * d0 + p1[l] * d1 + p2[l] * d2;
          }
      }
      for (int k = 0; k < bi.rotations; ++k) {
        double s[L], c[L];
        if (bi.rot_stream[k] < fdf) {
          const double* sc = osc + bi.rot_col[k] * 2 * L;
          for (std::size_t l = 0; l < L; ++l) s[l] = sc[l], c[l] = sc[L + l];
        } else {
          double x[L];
          const float* col = xhat + bi.rot_stream[k];
          for (std::size_t l = 0; l < L; ++l) x[l] = static_cast<double>(col[row[l]]);
          sincos_lanes(x, s, c);
        }
        switch (bi.rot_axis[k]) {
          case 0: rotate_pair<1, 2>(A, s, c); break;  // R_x
          case 1: rotate_pair<2, 0>(A, s, c); break;  // R_y
          default: rotate_pair<0, 1>(A, s, c); break; // R_z
        }
      }
      if (bi.parent < 0) {
        double t[3][L] = {};
        for (int k = 0; k < bi.translations; ++k) {
          const float* col = xhat + bi.tr_stream[k];
          for (std::size_t l = 0; l < L; ++l) t[bi.tr_axis[k]][l] = static_cast<double>(col[row[l]]);
        }
        for (int r = 0; r < 3; ++r)
          for (std::size_t l = 0; l < L; ++l) p[r * L + l] = t[r][l] + M.root_position[r];
      } else {
        const double* pp = node[bi.parent] + 9 * L;
        for (int r = 0; r < 3; ++r) {
          const double *a0 = A + (3 * r) * L, *a1 = a0 + L, *a2 = a1 + L;
          for (std::size_t l = 0; l < L; ++l)
            p[r * L + l] = pp[r * L + l] + a0[l] * bi.o[0] + a1[l] * bi.o[1] + a2[l] * bi.o[2];
        }
      }
      node[b] = A;
      const double* po = orig + b * kBone + 9 * L;  // eq. 8's ‖p − p̂‖
      for (std::size_t l = 0; l < L; ++l) {
        const double dx = po[l] - p[l], dy = po[L + l] - p[L + l], dz = po[2 * L + l] - p[2 * L + l];
        const double e = std::sqrt(dx * dx + dy * dy + dz * dz) * valid[l];
        sum[l] += e;
        mx[l] = std::max(mx[l], e);
      }
    }
  }
  FkError out;
  for (std::size_t l = 0; l < L; ++l) {
    out.sum += sum[l];
    out.max = std::max(out.max, mx[l]);
  }
  return out;
}

FkError run_baseline(const FkModel& M, const float* x, std::size_t fdf, double* w, const double** node) {
  return run(M, x, fdf, w, node);
}
__attribute__((target("avx2"))) FkError run_avx2(const FkModel& M, const float* x, std::size_t fdf, double* w,
                                                 const double** node) {
  return run(M, x, fdf, w, node);
}
__attribute__((target("avx512f,avx512dq,avx512vl,prefer-vector-width=512"))) FkError run_avx512(
    const FkModel& M, const float* x, std::size_t fdf, double* w, const double** node) {
  return run(M, x, fdf, w, node);
}

bool cpu_has_avx512_fk() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512vl") && cpu_has_avx2();
  return yes;
}

}  // namespace

bool fk_path_supported(DecoderPath p) {
  switch (p) {
    case DecoderPath::avx2: return cpu_has_avx2();
    case DecoderPath::avx512: return cpu_has_avx512_fk();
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
                                 p == DecoderPath::avx2 ? "AVX2" : "AVX-512 F/DQ/VL"));
  return p;
}

FkError block_fk_error(const FkModel& model, const float* xhat, std::size_t fdf, DecoderPath path, FkScratch& scratch) {
  const std::size_t J = model.bones.size();
  scratch.work.resize(J * 12 * L);
  scratch.node.resize(J);
  double* work = scratch.work.data();
  const double** node = scratch.node.data();
  switch (resolve_fk_path(path)) {
    case DecoderPath::avx512: return run_avx512(model, xhat, fdf, work, node);
    case DecoderPath::avx2: return run_avx2(model, xhat, fdf, work, node);
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return run_baseline(model, xhat, fdf, work, node);
}

void sincos_degrees(const double* deg, double* s, double* c) { sincos_lanes(deg, s, c); }

}  // namespace bap::bapindex::impl
