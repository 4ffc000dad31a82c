#include "codecs/bounded/impl/allocation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "codecs/bounded/impl/steps.h"
#include "base/error.h"

namespace bap::bounded::impl {
namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
}  // namespace

Allocation lever_arm_allocation(const Motion& m, const JointPositions& P) {
  const Skeleton& s = m.skeleton;
  const std::size_t nb = s.bones.size(), cols = static_cast<std::size_t>(m.dofs());
  const bool asf = s.convention == Skeleton::Convention::asf;
  Allocation a;
  a.shape.resize(cols);
  a.lever.assign(cols, 1.0);
  a.rotation.resize(cols);
  a.chain_columns.resize(nb);
  // Subtree of each bone, and the column range of each bone.
  std::vector<int> first_col(nb);
  for (std::size_t b = 0, c = 0; b < nb; ++b) {
    first_col[b] = static_cast<int>(c);
    c += s.bones[b].dofs.size();
  }
  std::vector<std::vector<int>> subtree(nb);
  for (std::size_t j = 0; j < nb; ++j)
    for (int b = static_cast<int>(j); b >= 0; b = s.bones[static_cast<std::size_t>(b)].parent)
      subtree[static_cast<std::size_t>(b)].push_back(static_cast<int>(j));
  for (std::size_t b = 0; b < nb; ++b) {
    const Bone& bone = s.bones[b];
    // The point a bone's own rotation turns about: ASF, the start of its segment (its parent's end,
    // the root position for the root); BVH, the joint itself.
    const int pivot = asf && bone.parent >= 0 ? bone.parent : static_cast<int>(b);
    double r = 0;
    for (Eigen::Index t = 0; t < P.rows(); ++t) {
      const double* row = P.row(t).data();
      for (int j : subtree[b]) {
        const double dx = row[3 * j] - row[3 * pivot], dy = row[3 * j + 1] - row[3 * pivot + 1],
                     dz = row[3 * j + 2] - row[3 * pivot + 2];
        r = std::max(r, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    }
    for (std::size_t k = 0; k < bone.dofs.size(); ++k) {
      const auto c = static_cast<std::size_t>(first_col[b]) + k;
      a.rotation[c] = is_rotation(bone.dofs[k]) ? 1 : 0;
      if (a.rotation[c]) a.lever[c] = r;
      for (int j : subtree[b]) a.chain_columns[static_cast<std::size_t>(j)].push_back(static_cast<int>(c));
    }
  }
  for (std::size_t c = 0; c < cols; ++c) {
    // Translations: each of the (up to 3) axes moves every joint by ≤ step/2.
    const double w = a.rotation[c] ? std::max(a.lever[c], 1e-6) * kDegToRad / 2 : 0.5;
    a.shape[c] = 1.0 / w;
  }
  return a;
}

double bound_of(const Allocation& a, const std::vector<double>& steps) {
  double worst = 0;
  for (const auto& chain : a.chain_columns) {
    double rot = 0, trans2 = 0;
    for (int c : chain) {
      const auto cu = static_cast<std::size_t>(c);
      if (a.rotation[cu])
        rot += steps[cu] / 2 * kDegToRad * a.lever[cu];
      else
        trans2 += steps[cu] * steps[cu] / 4;
    }
    worst = std::max(worst, rot + std::sqrt(trans2));
  }
  return worst;
}

Steps steps_for(const Allocation& a, double g, const MotionMatrix& X, double max_abs_k) {
  const std::size_t cols = a.shape.size();
  std::vector<double> want(cols);
  for (std::size_t c = 0; c < cols; ++c) {
    const double peak = X.col(static_cast<Eigen::Index>(c)).cwiseAbs().maxCoeff();
    want[c] = std::max(g * a.shape[c], peak / max_abs_k);
  }
  Steps s;
  const double lo = *std::min_element(want.begin(), want.end());
  float base = static_cast<float>(lo);
  if (static_cast<double>(base) > lo) base = std::nextafter(base, 0.0f);
  if (!(base > 0) || !std::isfinite(base))
    throw UsageError(fmt::format("bounded-rans: step {} is outside what the container stores", lo));
  s.base = base;
  s.code.resize(cols);
  s.step.resize(cols);
  for (std::size_t c = 0; c < cols; ++c) {
    int v = static_cast<int>(std::floor(16 * std::log2(want[c] / base)));
    v = std::clamp(v, 0, 255);
    while (v > 0 && step_of(base, static_cast<std::uint8_t>(v)) > want[c]) --v;
    while (v < 255 && step_of(base, static_cast<std::uint8_t>(v + 1)) <= want[c]) ++v;
    s.code[c] = static_cast<std::uint8_t>(v);
    s.step[c] = step_of(base, s.code[c]);
  }
  return s;
}

void quantize(const MotionMatrix& X, const std::vector<double>& step, MotionMatrix& recon, std::vector<std::int32_t>* k,
              Arithmetic a) {
  const Eigen::Index n = X.rows(), m = X.cols();
  recon.resize(n, m);
  if (k) k->resize(static_cast<std::size_t>(n * m));
  for (Eigen::Index t = 0; t < n; ++t)
    for (Eigen::Index c = 0; c < m; ++c) {
      const double s = step[static_cast<std::size_t>(c)];
      const auto q = static_cast<std::int32_t>(std::llround(static_cast<double>(X(t, c)) / s));
      recon(t, c) = value_of(q, s, a);
      if (k) (*k)[static_cast<std::size_t>(t * m + c)] = q;
    }
}

}  // namespace bap::bounded::impl
