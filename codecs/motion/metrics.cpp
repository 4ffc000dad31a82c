#include "codecs/motion/metrics.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace bap {

namespace {
void check_shapes(const JointPositions& a, const JointPositions& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.cols() % 3 != 0)
    throw UsageError("DEF: joint position matrices differ in shape");
}
}  // namespace

double def_only(const JointPositions& a, const JointPositions& b) {
  check_shapes(a, b);
  const Eigen::Index n = a.rows(), J = a.cols() / 3;
  if (n == 0) return 0;
  double sum = 0;  // eq. 7 summed over joints, eq. 8 divides by n
  for (Eigen::Index i = 0; i < n; ++i) {
    const double* p = a.row(i).data();
    const double* q = b.row(i).data();
    for (Eigen::Index j = 0; j < J; ++j) {
      const double dx = p[3 * j] - q[3 * j], dy = p[3 * j + 1] - q[3 * j + 1], dz = p[3 * j + 2] - q[3 * j + 2];
      sum += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  return sum / static_cast<double>(n);
}

Distortion distortion(const JointPositions& a, const JointPositions& b, double metres_per_unit,
                      std::span<const int> joints) {
  check_shapes(a, b);
  Distortion d;
  d.metres_per_unit = metres_per_unit;
  const Eigen::Index n = a.rows();
  std::vector<int> all;
  if (joints.empty()) {
    for (int j = 0; j < a.cols() / 3; ++j) all.push_back(j);
    joints = all;
  }
  for (int j : joints)
    if (j < 0 || 3 * static_cast<Eigen::Index>(j) >= a.cols()) throw UsageError("DEF: joint index out of range");
  if (n == 0 || joints.empty()) return d;
  std::vector<double> e;
  e.reserve(static_cast<std::size_t>(n) * joints.size());
  double sum = 0, sq = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int j : joints) {
      const double dist = (a.block<1, 3>(i, 3 * j) - b.block<1, 3>(i, 3 * j)).norm();
      e.push_back(dist);
      sum += dist;
      sq += dist * dist;
      if (dist > d.max_error) {
        d.max_error = dist;
        d.max_frame = i;
        d.max_joint = j;
      }
    }
  d.def = sum / static_cast<double>(n);
  d.rms_error = std::sqrt(sq / static_cast<double>(e.size()));
  // 99th percentile, nearest rank
  const std::size_t k = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(e.size()))) - 1;
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
  d.p99_error = e[k];
  return d;
}

Distortion distortion(const Motion& original, const MotionMatrix& reconstructed) {
  ForwardKinematics fk(original.skeleton);
  return distortion(fk.positions(original.X), fk.positions(reconstructed), original.skeleton.metres_per_unit,
                    distinct_joints(original.skeleton));
}

}  // namespace bap
