#include "codecs/motion/kinematics.h"

#include <cmath>

#include "base/error.h"

namespace bap {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Rotation about one axis (0 = x, 1 = y, 2 = z) by `rad`.
Eigen::Matrix3d axis_rotation(int axis, double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

int axis_of(char c) { return c == 'X' || c == 'x' ? 0 : (c == 'Y' || c == 'y' ? 1 : 2); }

}  // namespace

Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& deg_xyz, std::string_view order) {
  // The first axis in `order` is applied first: "XYZ" gives Rz·Ry·Rx.
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int a = axis_of(c);
    r = axis_rotation(a, deg_xyz[a] * kDeg) * r;
  }
  return r;
}

ForwardKinematics::ForwardKinematics(const Skeleton& s) : skeleton_(&s) {
  const std::size_t nb = s.bones.size();
  C_.resize(nb);
  Cinv_.resize(nb);
  offset_.resize(nb);
  first_col_.resize(nb);
  int col = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const Bone& bone = s.bones[b];
    C_[b] = s.convention == Skeleton::Convention::asf ? euler_to_matrix(bone.axis_deg, bone.axis_order)
                                                       : Eigen::Matrix3d::Identity();
    Cinv_[b] = C_[b].transpose();
    offset_[b] = bone.length * bone.direction;
    first_col_[b] = col;
    col += static_cast<int>(bone.dofs.size());
  }
  // Parents must come first (true for ASF files we accept? not necessarily: compute an order).
  order_.reserve(nb);
  std::vector<int> stack{0};
  while (!stack.empty()) {
    int b = stack.back();
    stack.pop_back();
    order_.push_back(b);
    for (auto it = s.bones[static_cast<std::size_t>(b)].children.rbegin();
         it != s.bones[static_cast<std::size_t>(b)].children.rend(); ++it)
      stack.push_back(*it);
  }
  R_.resize(nb);
}

void ForwardKinematics::pose_bone(int b, const float* row, double* out, Eigen::Matrix3d* R) const {
  const Skeleton& s = *skeleton_;
  const bool asf = s.convention == Skeleton::Convention::asf;
  const Bone& bone = s.bones[static_cast<std::size_t>(b)];
  // M from the frame's angles, and the root translation.
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const float* v = row + first_col_[static_cast<std::size_t>(b)];
  for (std::size_t k = 0; k < bone.dofs.size(); ++k) {
    const DofKind d = bone.dofs[k];
    if (is_rotation(d)) {
      // ASF: the first dof is applied first (M = R_last ··· R_first); BVH: channels multiply left to right.
      const Eigen::Matrix3d r = axis_rotation(dof_axis(d), v[k] * kDeg);
      M = asf ? Eigen::Matrix3d(r * M) : Eigen::Matrix3d(M * r);
    } else {
      t[dof_axis(d)] = v[k];
    }
  }
  double* p = out + 3 * b;
  const std::size_t bi = static_cast<std::size_t>(b);
  if (bone.parent < 0) {
    R[bi] = asf ? Eigen::Matrix3d(C_[bi] * M * Cinv_[bi]) : M;
    Eigen::Vector3d pos = t + (asf ? s.root_position : offset_[bi]);
    p[0] = pos.x(); p[1] = pos.y(); p[2] = pos.z();
    return;
  }
  const std::size_t pi = static_cast<std::size_t>(bone.parent);
  const double* pp = out + 3 * bone.parent;
  Eigen::Vector3d d;
  if (asf) {
    R[bi] = R[pi] * C_[bi] * M * Cinv_[bi];
    d = R[bi] * offset_[bi];
  } else {
    d = R[pi] * offset_[bi];
    R[bi] = R[pi] * M;
  }
  p[0] = pp[0] + d.x(); p[1] = pp[1] + d.y(); p[2] = pp[2] + d.z();
}

void ForwardKinematics::pose(const float* row, double* out) const { pose(row, out, R_.data()); }

void ForwardKinematics::pose(const float* row, double* out, Eigen::Matrix3d* rotations) const {
  for (int b : order_) pose_bone(b, row, out, rotations);
}

void ForwardKinematics::repose(const float* row, const std::vector<int>& bones, double* out,
                               Eigen::Matrix3d* rotations) const {
  for (int b : bones) pose_bone(b, row, out, rotations);
}

std::vector<int> ForwardKinematics::bones_below(int column) const {
  const Skeleton& s = *skeleton_;
  int owner = -1;
  for (std::size_t b = 0; b < s.bones.size(); ++b)
    if (column >= first_col_[b] && column < first_col_[b] + static_cast<int>(s.bones[b].dofs.size()))
      owner = static_cast<int>(b);
  std::vector<char> below(s.bones.size(), 0);
  std::vector<int> out;
  for (int b : order_) {  // parents first, so a bone's parent is marked before it
    const int parent = s.bones[static_cast<std::size_t>(b)].parent;
    if (b == owner || (parent >= 0 && below[static_cast<std::size_t>(parent)])) {
      below[static_cast<std::size_t>(b)] = 1;
      out.push_back(b);
    }
  }
  return out;
}

void ForwardKinematics::bone_frame(const double* xyz, const Eigen::Matrix3d* R, int b, Eigen::Vector3d& origin,
                                   Eigen::Matrix3d& axes) const {
  const Skeleton& s = *skeleton_;
  const bool asf = s.convention == Skeleton::Convention::asf;
  const std::size_t bi = static_cast<std::size_t>(b);
  const int parent = s.bones[bi].parent;
  const double* o = xyz + 3 * bi;
  if (asf && parent >= 0) o = xyz + 3 * parent;
  if (asf && parent < 0) o = xyz;  // the root: its position
  origin = Eigen::Vector3d(o[0], o[1], o[2]);
  axes = asf ? Eigen::Matrix3d(R[bi] * C_[bi]) : R[bi];
}

void ForwardKinematics::pose_frames(const float* row, double* out_xyz, double* out_origin,
                                    Eigen::Matrix3d* out_axes) const {
  pose(row, out_xyz);
  for (std::size_t b = 0; b < skeleton_->bones.size(); ++b) {
    Eigen::Vector3d o;
    bone_frame(out_xyz, R_.data(), static_cast<int>(b), o, out_axes[b]);
    out_origin[3 * b] = o.x();
    out_origin[3 * b + 1] = o.y();
    out_origin[3 * b + 2] = o.z();
  }
}

std::vector<int> distinct_joints(const Skeleton& s) {
  std::vector<int> out;
  for (std::size_t b = 0; b < s.bones.size(); ++b)
    if (s.bones[b].parent < 0 || s.bones[b].length > 0) out.push_back(static_cast<int>(b));
  return out;
}

void ForwardKinematics::positions(const MotionMatrix& X, JointPositions& out) const {
  if (static_cast<std::size_t>(X.cols()) != skeleton_->dof_count())
    throw UsageError("FK: motion has " + std::to_string(X.cols()) + " columns, skeleton has " +
                     std::to_string(skeleton_->dof_count()) + " dofs");
  out.resize(X.rows(), 3 * joints());
  for (Eigen::Index i = 0; i < X.rows(); ++i) pose(X.row(i).data(), out.row(i).data());
}

JointPositions ForwardKinematics::positions(const MotionMatrix& X) const {
  JointPositions out;
  positions(X, out);
  return out;
}

}  // namespace bap
