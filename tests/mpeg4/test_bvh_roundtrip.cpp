// BVH round trip (issue 12 item 6), here beside the mpeg4 tests since it decodes a stream: End Sites kept,
// BVH written back within print precision, and a decoded stream's DEF checked by a BVH FK written here.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>

#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"
#include "codecs/mpeg4/mpeg4.h"
#include "test_data.h"

using namespace bap;

namespace {

std::vector<std::filesystem::path> bvh_clips() {
  std::vector<std::filesystem::path> out;
  for (const auto& dir : {test::data_dir(), test::source_dir().parent_path() / "shared" / "data" / "cmu-bvh"})
    if (std::filesystem::is_directory(dir))
      for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".bvh") out.push_back(e.path());
  return out;
}

// BVH FK from the format: a joint's point is its parent's point + R_parent·OFFSET (the root adds
// its position channels to its OFFSET); R = R_parent · R(ch1)·R(ch2)·R(ch3) in channel order.
// Every joint and End Site, one point each (n × 3·bones).
std::vector<Eigen::Vector3d> bvh_points(const Skeleton& s, const float* row) {
  std::vector<Eigen::Vector3d> p(s.bones.size());
  std::vector<Eigen::Matrix3d> R(s.bones.size());
  int col = 0;
  for (std::size_t b = 0; b < s.bones.size(); ++b) {  // the reader lists parents before children
    const Bone& bone = s.bones[b];
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (DofKind d : bone.dofs) {
      const double v = row[col++];
      if (is_rotation(d))
        M = M * Eigen::AngleAxisd(v * M_PI / 180, Eigen::Vector3d::Unit(dof_axis(d))).toRotationMatrix();
      else
        t[dof_axis(d)] = v;
    }
    const Eigen::Vector3d offset = bone.length * bone.direction;
    if (bone.parent < 0) {
      p[b] = offset + t;
      R[b] = M;
    } else {
      const auto q = static_cast<std::size_t>(bone.parent);
      REQUIRE(q < b);
      p[b] = p[q] + R[q] * offset;
      R[b] = R[q] * M;
    }
  }
  return p;
}

// DEF (eq. 8) over the points, each distinct point once: a joint with a zero OFFSET is its parent's point.
double def_bvh(const Skeleton& s, const MotionMatrix& a, const MotionMatrix& b) {
  double sum = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const auto pa = bvh_points(s, a.row(i).data()), pb = bvh_points(s, b.row(i).data());
    for (std::size_t j = 0; j < pa.size(); ++j)
      if (j == 0 || s.bones[j].length > 0) sum += (pa[j] - pb[j]).norm();
  }
  return sum / static_cast<double>(a.rows());
}

}  // namespace

TEST_CASE("BVH clips are written back and read again within print precision, End Sites included", "[motion][bvh]") {
  const auto clips = bvh_clips();
  REQUIRE(!clips.empty());  // data/131_01.bvh is in the repository
  for (const auto& path : clips) {
    INFO(path.string());
    const Motion a = read_bvh(path);
    const std::string text = format_bvh(a);
    const Motion b = parse_bvh(text, "written.bvh");
    std::size_t end_sites = 0;
    for (const Bone& bone : a.skeleton.bones) end_sites += bone.end_site;
    const std::string original = read_text_file(path, 1 << 28);
    std::size_t in_file = 0;
    for (auto at = original.find("End Site"); at != std::string::npos; at = original.find("End Site", at + 1)) ++in_file;
    CHECK(end_sites == in_file);
    CHECK(end_sites > 0);
    REQUIRE(b.skeleton.bones.size() == a.skeleton.bones.size());
    for (std::size_t k = 0; k < a.skeleton.bones.size(); ++k) {
      const Bone &x = a.skeleton.bones[k], &y = b.skeleton.bones[k];
      CHECK(x.name == y.name);
      CHECK(x.parent == y.parent);
      CHECK(x.end_site == y.end_site);
      CHECK(x.dofs == y.dofs);
      CHECK((x.length * x.direction - y.length * y.direction).norm() <= 1e-12);
    }
    CHECK(b.skeleton.layout_hash() == a.skeleton.layout_hash());
    CHECK(b.fps == a.fps);
    REQUIRE(b.X.rows() == a.X.rows());
    CHECK((b.X.array() == a.X.array()).all());
    // The library's FK agrees with the one written here, on every joint and End Site.
    ForwardKinematics fk(a.skeleton);
    const JointPositions P = fk.positions(a.X);
    double worst = 0;
    for (Eigen::Index i = 0; i < a.frames(); i += 7) {
      const auto q = bvh_points(a.skeleton, a.X.row(i).data());
      for (std::size_t j = 0; j < q.size(); ++j)
        worst = std::max(worst, (P.block<1, 3>(i, 3 * static_cast<Eigen::Index>(j)).transpose() - q[j]).norm());
    }
    CHECK(worst <= 1e-9);
  }
}

TEST_CASE("an mpeg4 stream of a BVH clip decodes back to BVH — its DEF matches a BVH FK written here", "[motion][bvh]") {
  const Motion a = read_bvh(test::data_file("131_01.bvh"));
  mpeg4::Params p;
  p.step = 400;  // coarse, so DEF is well above rounding
  const Encoded e = mpeg4::encode(a, p);
  const MotionMatrix X = [&] {
    const StreamInfo info = mpeg4::stream_info(e.bytes, "x.m4b");
    MotionMatrix out(info.frames, info.dofs);
    mpeg4::decode(e.bytes, out, "x.m4b");
    return out;
  }();
  Motion decoded = a;
  decoded.X = X;
  decoded.source = "decoded";
  const Motion back = parse_bvh(format_bvh(decoded), "decoded.bvh");
  CHECK((back.X.array() == X.array()).all());
  const double def_here = def_bvh(a.skeleton, a.X, back.X);
  const Distortion d = distortion(a, back.X);
  CHECK(def_here > 0.01);
  CHECK(d.def == Approx(def_here).epsilon(1e-9));
  // Coinciding joints count once: the zero-OFFSET hip joints and the like are left out.
  std::size_t zero = 0;
  for (std::size_t b = 1; b < a.skeleton.bones.size(); ++b) zero += a.skeleton.bones[b].length == 0;
  CHECK(zero > 0);
  CHECK(distinct_joints(a.skeleton).size() == a.skeleton.bones.size() - zero);
}
