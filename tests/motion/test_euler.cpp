// Euler continuity (issue 12 item 7): same poses under an FK written here, smooth differences.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "codecs/motion/euler.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;

namespace {

Eigen::Matrix3d axis_rot(int axis, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}
int axis_of(char c) { return c == 'X' || c == 'x' ? 0 : (c == 'Y' || c == 'y' ? 1 : 2); }

// ASF/AMC forward kinematics from the format's definition: C from the bone's `axis` (first letter
// applied first), M = R(last dof) ··· R(first dof), world R = R_parent·C·M·C⁻¹, joint = parent +
// R·length·direction; the root adds its translation to the root position.
std::vector<Eigen::Vector3d> asf_fk(const Skeleton& s, const double* row) {
  std::vector<Eigen::Vector3d> pos(s.bones.size());
  std::vector<Eigen::Matrix3d> R(s.bones.size());
  std::vector<int> first(s.bones.size());
  int col = 0;
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    first[b] = col;
    col += static_cast<int>(s.bones[b].dofs.size());
  }
  std::vector<bool> done(s.bones.size(), false);
  for (std::size_t pass = 0; pass < s.bones.size(); ++pass)
    for (std::size_t b = 0; b < s.bones.size(); ++b) {
      const Bone& bone = s.bones[b];
      if (done[b] || (bone.parent >= 0 && !done[static_cast<std::size_t>(bone.parent)])) continue;
      Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
      for (char a : bone.axis_order) C = axis_rot(axis_of(a), bone.axis_deg[axis_of(a)]) * C;
      Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < bone.dofs.size(); ++k) {
        const double v = row[first[b] + static_cast<int>(k)];
        if (is_rotation(bone.dofs[k])) M = axis_rot(dof_axis(bone.dofs[k]), v) * M;
        else t[dof_axis(bone.dofs[k])] = v;
      }
      const Eigen::Matrix3d local = C * M * C.transpose();
      if (bone.parent < 0) {
        R[b] = local;
        pos[b] = s.root_position + t;
      } else {
        const auto p = static_cast<std::size_t>(bone.parent);
        R[b] = R[p] * local;
        pos[b] = pos[p] + R[b] * (bone.length * bone.direction);
      }
      done[b] = true;
    }
  return pos;
}

// Largest frame-to-frame change of a rotation column, over bones with three rotational dofs
// (`triples`) or over the others.
double max_rotation_step(const Skeleton& s, const std::vector<Column>& cols, const std::vector<double>& x,
                         Eigen::Index n, Eigen::Index m, bool triples) {
  double worst = 0;
  for (Eigen::Index i = 1; i < n; ++i)
    for (Eigen::Index c = 0; c < m; ++c) {
      const Bone& bone = s.bones[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)].bone)];
      const auto rot = std::count_if(bone.dofs.begin(), bone.dofs.end(), [](DofKind d) { return is_rotation(d); });
      if (is_rotation(cols[static_cast<std::size_t>(c)].dof) && (rot == 3) == triples)
        worst = std::max(worst, std::abs(x[static_cast<std::size_t>(i * m + c)] - x[static_cast<std::size_t>((i - 1) * m + c)]));
    }
  return worst;
}

}  // namespace

TEST_CASE("Euler continuity keeps every pose (FK within 1e-9) and removes the 180° flips, default clips",
          "[motion][euler]") {
  for (const std::string& clip : test::default_clips()) {
    INFO(clip);
    const Motion mo = read_motion(test::data_file(clip + ".amc"));
    const Eigen::Index n = mo.frames(), m = mo.dofs();
    std::vector<double> before(static_cast<std::size_t>(n * m));
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index c = 0; c < m; ++c) before[static_cast<std::size_t>(i * m + c)] = mo.X(i, c);
    std::vector<double> after = before;
    make_euler_continuous(mo.columns, after.data(), n, m);
    double fk_change = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto a = asf_fk(mo.skeleton, before.data() + i * m), b = asf_fk(mo.skeleton, after.data() + i * m);
      for (std::size_t j = 0; j < a.size(); ++j) fk_change = std::max(fk_change, (a[j] - b[j]).norm());
    }
    CHECK(fk_change <= 1e-9);
    const double step0 = max_rotation_step(mo.skeleton, mo.columns, before, n, m, true),
                 step1 = max_rotation_step(mo.skeleton, mo.columns, after, n, m, true);
    INFO("3-dof bones: largest rotation step before " << step0 << "°, after " << step1 << "°");
    CHECK(step1 <= step0);
    CHECK(step1 < 90);  // at 120 fps no joint turns 90° between frames
    // Bones with fewer rotational dofs have no second triple: each angle moves at most 180° (±360° only).
    CHECK(max_rotation_step(mo.skeleton, mo.columns, after, n, m, false) <= 180);
    // Frame 0 is kept as read.
    for (Eigen::Index c = 0; c < m; ++c) CHECK(after[static_cast<std::size_t>(c)] == before[static_cast<std::size_t>(c)]);
  }
}

TEST_CASE("Euler continuity undoes flips written into a real clip", "[motion][euler]") {
  // 02_03 has no flips of its own (3-dof steps < 90°): write the other triple, wrapped into
  // (−180°, 180°], on random frames of every 3-dof bone, and expect the original angles back.
  const Motion mo = read_motion(test::data_file("02_03.amc"));
  const Eigen::Index n = mo.frames(), m = mo.dofs();
  std::vector<double> orig(static_cast<std::size_t>(n * m));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index c = 0; c < m; ++c) orig[static_cast<std::size_t>(i * m + c)] = mo.X(i, c);
  auto wrap = [](double v) { return v - 360.0 * std::ceil((v - 180.0) / 360.0); };
  std::vector<double> x = orig;
  std::size_t flips = 0;
  std::uint32_t state = 12345;
  for (const Bone& bone : mo.skeleton.bones) {
    std::vector<Eigen::Index> rot;
    for (std::size_t c = 0; c < mo.columns.size(); ++c)
      if (&mo.skeleton.bones[static_cast<std::size_t>(mo.columns[c].bone)] == &bone && is_rotation(mo.columns[c].dof))
        rot.push_back(static_cast<Eigen::Index>(c));
    if (rot.size() != 3) continue;
    for (Eigen::Index i = 1; i < n; ++i) {
      state = state * 1664525u + 1013904223u;
      if ((state >> 24) % 5) continue;
      double* r = x.data() + i * m;
      r[rot[0]] = wrap(r[rot[0]] + 180);
      r[rot[1]] = wrap(180 - r[rot[1]]);
      r[rot[2]] = wrap(r[rot[2]] + 180);
      ++flips;
    }
  }
  REQUIRE(flips > 100);
  make_euler_continuous(mo.columns, x.data(), n, m);
  double worst = 0;
  for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, std::abs(x[k] - orig[k]));
  CHECK(worst <= 1e-9);
}

TEST_CASE("Euler continuity picks (a+180, 180-b, c+180) and ±360° on a hand-made flip", "[motion][euler]") {
  std::vector<Column> cols(4);
  cols[0] = {"b.rx", 1, DofKind::rx, 1};
  cols[1] = {"b.ry", 1, DofKind::ry, 1};
  cols[2] = {"b.rz", 1, DofKind::rz, 1};
  cols[3] = {"c.rx", 2, DofKind::rx, 1};  // a one-dof bone: only ±360°
  std::vector<double> x = {10, 80, -20, 170,  //
                           -168, 99, 162, -175};
  make_euler_continuous(cols, x.data(), 2, 4);
  CHECK(x[4] == Approx(12));   // −168 + 180
  CHECK(x[5] == Approx(81));   // 180 − 99
  CHECK(x[6] == Approx(-18));  // 162 + 180 − 360
  CHECK(x[7] == Approx(185));  // −175 + 360
}
