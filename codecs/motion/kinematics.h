#pragma once
// Forward kinematics in the ASF/AMC convention: R_world = R_parent · C · M · C⁻¹, and each joint
// (the bone's end point) adds R_world · (length · direction) to its parent's.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "codecs/motion/motion.h"

namespace bap {

// n × 3J, row-major: joint j of frame i is (i, 3j..3j+2). Joint 0 is the root position; joint k is
// the end point of bone k. Length units of the skeleton.
using JointPositions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Precomputed per-bone constants (C, C⁻¹, offsets), built once per skeleton.
class ForwardKinematics {
 public:
  explicit ForwardKinematics(const Skeleton& s);
  const Skeleton& skeleton() const { return *skeleton_; }
  int joints() const { return static_cast<int>(skeleton_->bones.size()); }

  // Not thread-safe (it keeps scratch rotations): use one instance per thread.
  // One frame: `row` holds the m values in Motion column order (m = skeleton.dof_count()).
  void pose(const float* row, double* out_xyz) const;
  // The same pose, and each bone's frame in world space: `out_origin` (3 per bone) is where the bone's
  // transform sits (ASF: the bone's start, its parent's end point or the root position; BVH: the
  // joint itself), `out_axes` (one per bone) its local axes (ASF: R_world · C, the axis frame; BVH: R_world).
  void pose_frames(const float* row, double* out_xyz, double* out_origin, Eigen::Matrix3d* out_axes) const;
  // Every frame of X (n × m) into out (resized to n × 3J).
  void positions(const MotionMatrix& X, JointPositions& out) const;
  JointPositions positions(const MotionMatrix& X) const;

  // For an encoder that changes one column at a time: pose() that keeps each bone's world rotation
  // (one per bone) in `rotations`, and repose(), which re-evaluates only `bones` (parents first, as
  // bones_below gives them) from row; the arithmetic is pose()'s, so the positions are the same.
  void pose(const float* row, double* out_xyz, Eigen::Matrix3d* rotations) const;
  void repose(const float* row, const std::vector<int>& bones, double* out_xyz, Eigen::Matrix3d* rotations) const;
  // Bone b's frame (pose_frames' definition) from a pose's positions and rotations.
  void bone_frame(const double* xyz, const Eigen::Matrix3d* rotations, int b, Eigen::Vector3d& origin,
                  Eigen::Matrix3d& axes) const;
  // The bone of column `column` and every bone below it, parents first: all whose positions it moves.
  std::vector<int> bones_below(int column) const;

 private:
  void pose_bone(int b, const float* row, double* out_xyz, Eigen::Matrix3d* rotations) const;

  const Skeleton* skeleton_;
  std::vector<Eigen::Matrix3d> C_, Cinv_;
  std::vector<Eigen::Vector3d> offset_;
  std::vector<int> first_col_;  // first column of each bone
  std::vector<int> order_;      // bones with parents first
  mutable std::vector<Eigen::Matrix3d> R_;  // world rotations of the current frame (scratch)
};

// The joints DEF counts: every position once. A bone of zero length (a BVH joint with a zero OFFSET)
// sits on its parent's point, so it is left out; End Sites are points and count.
std::vector<int> distinct_joints(const Skeleton& s);

// Rotation for Euler angles in degrees applied in `order` ("XYZ": R = Rz·Ry·Rx, x applied first).
Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& deg_xyz, std::string_view order);

}  // namespace bap
