#include "codecs/motion/virtual_points.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/error.h"

namespace bap {

VirtualPointError virtual_point_error(const ForwardKinematics& fk, const MotionMatrix& raw, const MotionMatrix& lossy,
                                      double metres_per_unit, double shell_cm) {
  if (raw.rows() != lossy.rows() || raw.cols() != lossy.cols())
    throw UsageError("virtual-point error: the raw and lossy motions differ in shape");
  if (!(metres_per_unit > 0) || !(shell_cm > 0)) throw UsageError("virtual-point error: needs a positive unit and shell");
  const auto nb = static_cast<std::size_t>(fk.joints());
  const double cm_per_unit = metres_per_unit * 100;
  const double shell = shell_cm / cm_per_unit;  // in the skeleton's length units
  std::vector<double> xyz(3 * nb), o_raw(3 * nb), o_lossy(3 * nb);
  std::vector<Eigen::Matrix3d> a_raw(nb), a_lossy(nb);
  std::vector<double> e;
  e.reserve(static_cast<std::size_t>(raw.rows()) * nb);
  VirtualPointError r;
  double sum = 0;
  for (Eigen::Index i = 0; i < raw.rows(); ++i) {
    fk.pose_frames(raw.row(i).data(), xyz.data(), o_raw.data(), a_raw.data());
    fk.pose_frames(lossy.row(i).data(), xyz.data(), o_lossy.data(), a_lossy.data());
    for (std::size_t b = 0; b < nb; ++b) {
      const Eigen::Vector3d dt = Eigen::Map<const Eigen::Vector3d>(&o_lossy[3 * b]) - Eigen::Map<const Eigen::Vector3d>(&o_raw[3 * b]);
      // The point shell·axis_k in the bone's frame: o + A·(shell e_k); its displacement, lossy − raw.
      double worst = 0;
      for (int k = 0; k < 2; ++k) worst = std::max(worst, (dt + shell * (a_lossy[b].col(k) - a_raw[b].col(k))).norm());
      e.push_back(worst);
      sum += worst;
      if (worst > r.max_cm) {
        r.max_cm = worst;
        r.max_frame = i;
        r.max_bone = static_cast<int>(b);
      }
    }
  }
  r.samples = e.size();
  if (e.empty()) return r;
  const std::size_t k = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(e.size()))) - 1;
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
  r.max_cm *= cm_per_unit;
  r.p99_cm = e[k] * cm_per_unit;
  r.mean_cm = sum / static_cast<double>(e.size()) * cm_per_unit;
  return r;
}

}  // namespace bap
