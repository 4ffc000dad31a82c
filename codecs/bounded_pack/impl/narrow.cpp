#include "codecs/bounded_pack/impl/narrow.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "codecs/bounded/impl/steps.h"
#include "codecs/bounded_pack/impl/widths.h"
#include "codecs/motion/kinematics.h"

namespace bap::bounded_pack::impl {
namespace {

using bounded::impl::Arithmetic;
using bounded::impl::value_of;
constexpr int kTries = 3;

// One block's frames: the original joint positions and bone frames, the
// reconstruction as the decoder computes it and its FK state (positions and
// each bone's rotation), so that a change to one column re-evaluates only the
// bones below it. A change must keep every joint within the bound and, since
// the bound is on joints only, every virtual point (ACL's metric,
// codecs/motion/virtual_points.h) within the bound or, where rounding already
// put it above, within what rounding gave: a twist of a short bone moves no
// joint but turns the bone's frame.
class BlockCheck {
public:
  BlockCheck(const ForwardKinematics &fk, std::size_t cols, double target, double shell)
      : fk_(fk), cols_(cols), bones_(static_cast<std::size_t>(fk.joints())), target_(target), shell_(shell),
        q_(3 * bones_), r_(bones_) {
    for (std::size_t c = 0; c < cols; ++c) below_.push_back(fk.bones_below(static_cast<int>(c)));
  }

  void load(const MotionMatrix &X, Eigen::Index first, std::uint32_t rows,
            const std::vector<std::int32_t> &k, const std::vector<double> &step) {
    rows_ = rows;
    p_.resize(rows * 3 * bones_);
    raw_origin_.resize(rows * bones_);
    raw_axes_.resize(rows * bones_);
    vp_limit_.resize(rows * bones_);
    state_q_.resize(rows * 3 * bones_);
    state_r_.resize(rows * bones_);
    recon_.resize(rows * cols_);
    std::vector<Eigen::Matrix3d> raw_r(bones_);
    for (std::uint32_t i = 0; i < rows; ++i) {
      double *p = p_.data() + i * 3 * bones_;
      fk_.pose(X.data() + (first + i) * X.cols(), p, raw_r.data());
      for (std::size_t b = 0; b < bones_; ++b)
        fk_.bone_frame(p, raw_r.data(), static_cast<int>(b), raw_origin_[i * bones_ + b], raw_axes_[i * bones_ + b]);
      for (std::size_t c = 0; c < cols_; ++c)
        recon_[i * cols_ + c] = value_of(k[(first + i) * cols_ + c], step[c], Arithmetic::f32_product);
      double *q = state_q_.data() + i * 3 * bones_;
      Eigen::Matrix3d *r = state_r_.data() + i * bones_;
      fk_.pose(recon_.data() + i * cols_, q, r);
      for (std::size_t b = 0; b < bones_; ++b)
        vp_limit_[i * bones_ + b] = std::max(target_, vp_error(i, static_cast<int>(b), q, r));
    }
  }
  float &value(std::uint32_t row, std::size_t c) { return recon_[row * cols_ + c]; }
  // With column c's values changed (value()), every frame but the first
  // (which narrowing leaves alone) within the limits; only c's bones can move.
  bool meets(std::size_t c) {
    const std::vector<int> &bones = below_[c];
    for (std::uint32_t i = 1; i < rows_; ++i) {
      std::copy_n(state_q_.data() + i * 3 * bones_, 3 * bones_, q_.data());
      std::copy_n(state_r_.data() + i * bones_, bones_, r_.data());
      fk_.repose(recon_.data() + i * cols_, bones, q_.data(), r_.data());
      const double *p = p_.data() + i * 3 * bones_;
      for (const int b : bones) {
        const std::size_t j = 3 * static_cast<std::size_t>(b);
        const double dx = p[j] - q_[j], dy = p[j + 1] - q_[j + 1], dz = p[j + 2] - q_[j + 2];
        if (std::sqrt(dx * dx + dy * dy + dz * dz) > target_) return false;
        if (vp_error(i, b, q_.data(), r_.data()) > vp_limit_[i * bones_ + static_cast<std::size_t>(b)]) return false;
      }
    }
    return true;
  }
  // Column c's change kept: its bones' FK state follows.
  void commit(std::size_t c) {
    for (std::uint32_t i = 1; i < rows_; ++i)
      fk_.repose(recon_.data() + i * cols_, below_[c], state_q_.data() + i * 3 * bones_,
                 state_r_.data() + i * bones_);
  }

private:
  // virtual_points.cpp's sample error of bone b in row i: the larger of the two
  // points' (shell along the frame's x and y axes) distances.
  double vp_error(std::uint32_t i, int b, const double *q, const Eigen::Matrix3d *r) const {
    Eigen::Vector3d o;
    Eigen::Matrix3d a;
    fk_.bone_frame(q, r, b, o, a);
    const std::size_t s = i * bones_ + static_cast<std::size_t>(b);
    const Eigen::Vector3d dt = o - raw_origin_[s];
    double worst = 0;
    for (int k = 0; k < 2; ++k) worst = std::max(worst, (dt + shell_ * (a.col(k) - raw_axes_[s].col(k))).norm());
    return worst;
  }

  const ForwardKinematics &fk_;
  std::size_t cols_, bones_;
  double target_, shell_;
  std::uint32_t rows_ = 0;
  std::vector<std::vector<int>> below_;  // per column: the bones it moves
  std::vector<double> p_, state_q_, q_, vp_limit_;
  std::vector<Eigen::Vector3d> raw_origin_;
  std::vector<Eigen::Matrix3d> raw_axes_, state_r_, r_;
  std::vector<float> recon_;
};

// The residual range of column c over a block's rows (k of the block, column
// stride `stride`) under its predictor.
std::pair<std::int64_t, std::int64_t> residual_range(const std::int32_t *k, std::size_t stride, std::uint32_t rows,
                                                     bool order2) {
  std::int64_t lo = 0, hi = 0;
  for (std::uint32_t i = 1; i < rows; ++i) {
    const std::int64_t k1 = k[(i - 1) * stride], k2 = i >= 2 ? k[(i - 2) * stride] : k1;
    const std::int64_t e = k[i * stride] - (order2 ? 2 * k1 - k2 : k1);
    lo = i == 1 ? e : std::min(lo, e);
    hi = i == 1 ? e : std::max(hi, e);
  }
  return {lo, hi};
}

} // namespace

void narrow_blocks(const Motion &m, const std::vector<double> &step, const std::vector<bool> &order2,
                   std::uint32_t block, double target_units, double max_abs_k, std::vector<std::int32_t> &k,
                   NarrowReport &report) {
  const ForwardKinematics fk(m.skeleton);
  const auto n = static_cast<std::uint32_t>(m.frames());
  const auto cols = static_cast<std::size_t>(m.dofs());
  // ACL's 3 cm shell (codecs/motion/virtual_points.h), in length units.
  BlockCheck check(fk, cols, target_units, 3.0 / (m.skeleton.metres_per_unit * 100));
  std::vector<int> width(cols);
  std::vector<std::size_t> order(cols);
  std::vector<std::int32_t> trial(block);
  std::vector<int> fails(cols);
  for (std::uint32_t f = 0; f < n; f += block) {
    const std::uint32_t rows = std::min(block, n - f);
    if (rows < 2) continue;
    check.load(m.X, f, rows, k, step);
    std::int32_t *kb = k.data() + std::size_t{f} * cols;
    for (std::size_t c = 0; c < cols; ++c) {
      const auto [lo, hi] = residual_range(kb + c, cols, rows, order2[c]);
      width[c] = std::min(width_for(lo, hi, 0), width_for(lo, hi, 1));
    }
    // One bit at a time, widest columns first, so that no column takes all
    // of the block's slack. A column that failed stays failed: the others'
    // narrowings only use up slack.
    std::fill(fails.begin(), fails.end(), 0);
    for (bool changed = true; changed;) {
      changed = false;
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return width[a] > width[b]; });
      for (const std::size_t c : order) {
        if (width[c] == 0) break;
        if (fails[c] >= kTries) continue;
        bool kept_one = false;
        const int w = width[c] - 1;
        for (int up = 0; up <= 1; ++up) {
          const auto [lo, hi] = residuals_held(w, up);
          // Closed loop: each row's residual the nearest to the exact value
          // that the narrower range holds.
          std::int64_t k1 = kb[c], k2 = k1;
          bool fits = true;
          trial[0] = kb[c];
          for (std::uint32_t i = 1; i < rows && fits; ++i) {
            const std::int64_t pred = order2[c] && i >= 2 ? 2 * k1 - k2 : k1;
            const double exact = static_cast<double>(m.X(f + i, static_cast<Eigen::Index>(c))) / step[c];
            const std::int64_t e = std::clamp<std::int64_t>(std::llround(exact - static_cast<double>(pred)), lo, hi);
            const std::int64_t kn = pred + e;
            fits = std::abs(static_cast<double>(kn)) < max_abs_k;
            trial[i] = static_cast<std::int32_t>(kn);
            k2 = k1;
            k1 = kn;
          }
          ++report.tried;
          if (!fits) continue;
          std::vector<float> kept(rows);
          for (std::uint32_t i = 1; i < rows; ++i) {
            kept[i] = check.value(i, c);
            check.value(i, c) = value_of(trial[i], step[c], Arithmetic::f32_product);
          }
          if (check.meets(c)) {
            check.commit(c);
            for (std::uint32_t i = 1; i < rows; ++i) kb[i * cols + c] = trial[i];
            width[c] = w;
            ++report.kept;
            changed = kept_one = true;
            break;
          }
          for (std::uint32_t i = 1; i < rows; ++i) check.value(i, c) = kept[i];
        }
        if (!kept_one) ++fails[c];
      }
    }
  }
}

} // namespace bap::bounded_pack::impl
