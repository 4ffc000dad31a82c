// ACL's virtual-point error (codecs/motion/virtual_points.h) on three corpus trials, one of them CRLF
// throughout (127_08: its ASF and AMC), one with a CRLF ASF (49_05), one LF (16_49): the default suite's
// only reads of ../shared/data/corpus. Expected values from geometry, not from the code: a rigid offset
// of the root moves every virtual point by that offset; turning a leaf bone by Δ about the axis of its
// first dof leaves that axis's point in place and moves the other by the chord 2·3 cm·sin(Δ/2).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/virtual_points.h"
#include "test_data.h"

using namespace bap;
namespace fs = std::filesystem;

namespace {
fs::path corpus_trial(const std::string& rel) {
  const fs::path p = test::source_dir().parent_path() / "shared" / "data" / "corpus" / rel;
  INFO("the corpus trial " << p << " (../shared/data/corpus beside the checkout)");
  REQUIRE(fs::exists(p));
  return p;
}
bool has_crlf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s.find("\r\n") != std::string::npos;
}
}  // namespace

TEST_CASE("virtual points 3 cm from each bone: 0 for the raw pose, the offset for a moved root, the chord for a turned leaf bone",
          "[corpus][metrics]") {
  for (const char* rel : {"127/127_08.amc", "49/49_05.amc", "16/16_49.amc"}) {
    const fs::path amc = corpus_trial(rel);
    INFO(rel);
    if (std::string(rel) == "127/127_08.amc") {
      CHECK(has_crlf(amc));
      CHECK(has_crlf(find_asf_for(amc)));
    }
    if (std::string(rel) == "49/49_05.amc") CHECK(has_crlf(find_asf_for(amc)));
    const Motion m = read_motion(amc);
    REQUIRE(m.frames() > 100);
    const ForwardKinematics fk(m.skeleton);
    const double mpu = m.skeleton.metres_per_unit, cm_per_unit = mpu * 100;
    const auto bones = static_cast<std::size_t>(fk.joints());

    const VirtualPointError same = virtual_point_error(fk, m.X, m.X, mpu);
    CHECK(same.max_cm == 0);
    CHECK(same.mean_cm == 0);
    CHECK(same.samples == static_cast<std::size_t>(m.frames()) * bones);

    // The root 0.25 units along x in every frame: every transform moves by that, no axis turns.
    int tx = -1;
    for (std::size_t c = 0; c < m.columns.size(); ++c)
      if (m.columns[c].bone == 0 && m.columns[c].dof == DofKind::tx) tx = static_cast<int>(c);
    REQUIRE(tx >= 0);
    MotionMatrix moved = m.X;
    moved.col(tx).array() += 0.25f;
    const VirtualPointError t = virtual_point_error(fk, m.X, moved, mpu);
    const double offset_cm = 0.25 * cm_per_unit;
    CHECK(t.max_cm == Approx(offset_cm).epsilon(1e-3));
    CHECK(t.mean_cm == Approx(offset_cm).epsilon(1e-3));
    CHECK(t.p99_cm == Approx(offset_cm).epsilon(1e-3));

    // A leaf bone whose first dof is a rotation, turned by 2° more in every frame.
    int leaf = -1;
    for (std::size_t b = 1; b < m.skeleton.bones.size(); ++b) {
      const Bone& bone = m.skeleton.bones[b];
      if (bone.children.empty() && !bone.dofs.empty() && is_rotation(bone.dofs.front())) leaf = static_cast<int>(b);
    }
    REQUIRE(leaf > 0);
    int col = -1;
    for (std::size_t c = 0; c < m.columns.size(); ++c)
      if (m.columns[c].bone == leaf && col < 0) col = static_cast<int>(c);
    REQUIRE(m.columns[static_cast<std::size_t>(col)].dof == m.skeleton.bones[static_cast<std::size_t>(leaf)].dofs.front());
    MotionMatrix turned = m.X;
    turned.col(col).array() += 2.0f;
    const VirtualPointError r = virtual_point_error(fk, m.X, turned, mpu);
    const double chord = 2 * 3.0 * std::sin(2.0 * M_PI / 180 / 2);
    // About x the y point moves by the chord, about y the x point, about z both; the other bones not at all.
    CHECK(r.max_cm == Approx(chord).epsilon(1e-4));
    CHECK(r.max_bone == leaf);
    CHECK(r.mean_cm == Approx(chord / static_cast<double>(bones)).epsilon(1e-4));  // one bone of `bones` moved
    CHECK(r.p99_cm == Approx(chord).epsilon(1e-4));  // 1/bones of the samples > 1 %
  }
}
