// Forward-kinematics invariants and DEF (eq. 7–8) on the real clips.
#include <catch2/catch.hpp>
#include <cmath>

#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"
#include "test_data.h"

using namespace bap;
using bap::test::data_file;

namespace {
Eigen::Vector3d joint(const JointPositions& p, Eigen::Index i, int j) { return p.block<1, 3>(i, 3 * j).transpose(); }
}  // namespace

TEST_CASE("FK keeps every bone length in every frame of every default clip", "[fk]") {
  for (const auto& clip : bap::test::default_clips()) {
    INFO(clip);
    Motion m = read_motion(data_file(clip + ".amc"));
    ForwardKinematics fk(m.skeleton);
    JointPositions p = fk.positions(m.X);
    double worst = 0;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      for (std::size_t b = 1; b < m.skeleton.bones.size(); ++b) {
        const Bone& bone = m.skeleton.bones[b];
        double len = (joint(p, i, static_cast<int>(b)) - joint(p, i, bone.parent)).norm();
        worst = std::max(worst, std::fabs(len - bone.length));
      }
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("an all-zero frame gives the ASF rest pose", "[fk]") {
  Motion m = read_motion(data_file("02_03.amc"));
  MotionMatrix zero = MotionMatrix::Zero(1, m.dofs());
  ForwardKinematics fk(m.skeleton);
  JointPositions p = fk.positions(zero);
  // Rest pose built independently: each joint is its parent's plus length · direction.
  std::vector<Eigen::Vector3d> rest(m.skeleton.bones.size(), Eigen::Vector3d::Zero());
  for (std::size_t b = 1; b < m.skeleton.bones.size(); ++b) {
    // bones are listed parents-first in the CMU ASF
    const Bone& bone = m.skeleton.bones[b];
    rest[b] = rest[static_cast<std::size_t>(bone.parent)] + bone.length * bone.direction;
  }
  for (std::size_t b = 0; b < rest.size(); ++b) {
    INFO(m.skeleton.bones[b].name);
    CHECK((joint(p, 0, static_cast<int>(b)) - rest[b]).norm() < 1e-9);
  }
}

TEST_CASE("a pure root translation moves every joint by the same vector", "[fk]") {
  Motion m = read_motion(data_file("16_01.amc"));
  ForwardKinematics fk(m.skeleton);
  MotionMatrix X = m.X.topRows(20);
  JointPositions before = fk.positions(X);
  const Eigen::Vector3d shift(12.5, -3.25, 40.0);
  for (int k = 0; k < 3; ++k) X.col(k).array() += static_cast<float>(shift[k]);
  JointPositions after = fk.positions(X);
  double worst = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (int j = 0; j < fk.joints(); ++j) {
      // the float column holds the shifted translation; compare against what it really holds
      Eigen::Vector3d moved = joint(after, i, j) - joint(before, i, j);
      Eigen::Vector3d root_moved = joint(after, i, 0) - joint(before, i, 0);
      worst = std::max(worst, (moved - root_moved).norm());
      CHECK((root_moved - shift).norm() < 1e-4);
    }
  CHECK(worst < 1e-9);
}

TEST_CASE("a 90° root yaw rotates every joint about the root", "[fk]") {
  Motion m = read_motion(data_file("02_01.amc"));
  ForwardKinematics fk(m.skeleton);
  MotionMatrix X = MotionMatrix::Zero(2, m.dofs());
  X.row(0) = m.X.row(50);
  X.row(0).segment(3, 3).setZero();  // root orientation zero, the rest of the pose kept
  X.row(1) = X.row(0);
  X(1, 4) = 90.0f;  // RY: yaw about the vertical (Y-up) axis
  JointPositions p = fk.positions(X);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int j = 0; j < fk.joints(); ++j) {
    Eigen::Vector3d rel0 = joint(p, 0, j) - joint(p, 0, 0);
    Eigen::Vector3d rel1 = joint(p, 1, j) - joint(p, 1, 0);
    CHECK((R * rel0 - rel1).norm() < 1e-5);
  }
  CHECK((joint(p, 0, 0) - joint(p, 1, 0)).norm() < 1e-12);
}

TEST_CASE("131_01 as AMC+ASF and as BVH: the same root trajectory frame by frame", "[fk][bvh]") {
  Motion a = read_motion(data_file("131_01.amc"));
  Motion b = read_motion(data_file("131_01.bvh"));
  REQUIRE(a.frames() == b.frames());
  JointPositions pa = ForwardKinematics(a.skeleton).positions(a.X);
  JointPositions pb = ForwardKinematics(b.skeleton).positions(b.X);
  double worst = 0;
  for (Eigen::Index i = 0; i < a.frames(); ++i) worst = std::max(worst, (joint(pa, i, 0) - joint(pb, i, 0)).norm());
  CHECK(worst < 2e-4);  // the BVH keeps 4 decimals
  // Root orientation too: AMC RX RY RZ (XYZ order) against BVH Zrotation Yrotation Xrotation.
  Eigen::Matrix3d ra = euler_to_matrix(a.X.row(100).segment(3, 3).cast<double>().transpose(), "XYZ");
  Eigen::Vector3d bz(b.X(100, 5), b.X(100, 4), b.X(100, 3));  // x, y, z from the Z Y X channels
  Eigen::Matrix3d rb = euler_to_matrix(bz, "XYZ");
  CHECK((ra - rb).norm() < 1e-4);
}

TEST_CASE("DEF: zero against itself, exact on a known shift, cm conversion", "[def]") {
  Motion m = read_motion(data_file("35_01.amc"));
  Distortion self = distortion(m, m.X);
  CHECK(self.def == 0.0);
  CHECK(self.max_error == 0.0);
  MotionMatrix Y = m.X;
  Y.col(1).array() += 1.0f;  // every joint moves 1 unit in every frame
  Distortion d = distortion(m, Y);
  // eq. 8: Σ over 31 joints of Σ over n frames of 1, divided by n = 31 (float rounding of TY aside)
  CHECK(d.def == Approx(31.0).epsilon(1e-5));
  CHECK(d.max_error == Approx(1.0).epsilon(1e-5));
  CHECK(d.rms_error == Approx(1.0).epsilon(1e-5));
  CHECK(d.def_cm() == Approx(31.0 * 0.0254 / 0.45 * 100).epsilon(1e-5));
  // A perturbation of one knee moves only the joints below it.
  MotionMatrix Z = m.X;
  Z.col(9).array() += 5.0f;  // ltibia.rx
  Distortion k = distortion(m, Z);
  CHECK(k.def > 0);
  CHECK(k.def < d.def);
  ForwardKinematics fk(m.skeleton);
  CHECK(def_only(fk.positions(m.X), fk.positions(Z)) == Approx(k.def));
}
