// ASF/AMC/BVH readers on the real CMU clips, and the AMC writer.
#include <catch2/catch.hpp>

#include <algorithm>

#include "base/error.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;
using bap::test::data_file;

TEST_CASE("02_03 jog: 62 DOF, 31 joints, CMU column order", "[motion][asf][amc]") {
  Motion m = read_motion(data_file("02_03.amc"));
  CHECK(m.dofs() == 62);
  CHECK(m.skeleton.bones.size() == 31);
  CHECK(m.frames() == 173);
  CHECK(m.fps == 120.0);
  CHECK(m.skeleton.max_depth() == 10);
  REQUIRE(m.columns.size() == 62);
  CHECK(m.columns[0].name == "root.TX");
  CHECK(m.columns[5].name == "root.RZ");
  CHECK(m.columns[6].name == "lfemur.rx");
  CHECK(m.columns[61].name == "rthumb.rz");
  // first frame of 02_03.amc: "root 9.28722 16.95 -34.2762 8.20944 3.39386 1.16184"
  CHECK(m.X(0, 0) == Approx(9.28722f));
  CHECK(m.X(0, 2) == Approx(-34.2762f));
  CHECK(m.X(0, 5) == Approx(1.16184f));
  // ASF units and a bone's fields
  const Skeleton& s = m.skeleton;
  CHECK(s.length_unit == 0.45);
  CHECK(s.angle_in_degrees);
  int lf = s.find_bone("lfemur");
  REQUIRE(lf > 0);
  CHECK(s.bones[lf].dofs.size() == 3);
  CHECK(s.bones[lf].limits.size() == 3);
  CHECK(s.bones[lf].limits[0].lo == -160.0);
  CHECK(s.bones[lf].limits[0].hi == 20.0);
  CHECK(s.bones[lf].axis_order == "XYZ");
  CHECK(s.bones[lf].axis_deg.z() == Approx(20.0));
  CHECK(s.bones[s.bones[lf].parent].name == "lhipjoint");
  CHECK(s.bones[lf].depth == 3);
  CHECK(s.bones[lf].direction.norm() == Approx(1.0));
}

TEST_CASE("every default clip reads with 62 columns and its README frame count", "[motion][amc]") {
  const std::vector<std::pair<std::string, int>> clips = {{"02_03", 173}, {"02_01", 343}, {"35_01", 358}, {"16_01", 322},
                                                          {"16_05", 295}, {"05_02", 1123}, {"131_01", 994}};
  for (const auto& [clip, frames] : clips) {
    INFO(clip);
    Motion m = read_motion(data_file(clip + ".amc"));
    CHECK(m.dofs() == 62);
    CHECK(m.frames() == frames);
    CHECK(m.X.allFinite());
  }
}

TEST_CASE("levels: depth map is configurable and printed", "[motion][levels]") {
  ReadOptions o;
  o.levels = LevelMap::parse("depth");
  Motion d = read_motion(data_file("02_03.amc"), {}, o);
  o.levels = LevelMap::parse("clamp:6");
  Motion c = read_motion(data_file("02_03.amc"), {}, o);
  o.levels = LevelMap::parse("scale:6");
  Motion s = read_motion(data_file("02_03.amc"), {}, o);
  int maxd = 0, maxc = 0, maxs = 0;
  for (std::size_t i = 0; i < d.columns.size(); ++i) {
    maxd = std::max(maxd, d.columns[i].level);
    maxc = std::max(maxc, c.columns[i].level);
    maxs = std::max(maxs, s.columns[i].level);
    CHECK(c.columns[i].level == std::min(d.columns[i].level, 6));
    CHECK(s.columns[i].level >= 1);
  }
  CHECK(d.columns[0].level == 1);
  CHECK(maxd == 10);  // lfingers/lthumb sit at depth 10
  CHECK(maxc == 6);
  CHECK(maxs == 6);
  CHECK_THROWS_AS(LevelMap::parse("clamp:0"), UsageError);
  CHECK_THROWS_AS(LevelMap::parse("nope"), UsageError);
}

TEST_CASE("AMC writer: reading the written file gives the same matrix", "[motion][amc][writer]") {
  for (const char* clip : {"02_03", "05_02"}) {
    Motion m = read_motion(data_file(std::string(clip) + ".amc"));
    std::string text = format_amc(m);
    Motion back = parse_amc(text, "written.amc", m.skeleton);
    REQUIRE(back.X.rows() == m.X.rows());
    CHECK(back.X == m.X);  // shortest round-trip formatting: bit-exact floats
    CHECK(back.first_frame == m.first_frame);
  }
}

TEST_CASE("BVH 131_01: 31 joints, 96 channels, 120 fps from Frame Time", "[motion][bvh]") {
  Motion b = read_motion(data_file("131_01.bvh"));
  const auto end_sites = std::count_if(b.skeleton.bones.begin(), b.skeleton.bones.end(), [](const Bone& x) { return x.end_site; });
  CHECK(b.skeleton.bones.size() - static_cast<std::size_t>(end_sites) == 31);
  CHECK(end_sites == 7);  // hands, thumbs, toes and head end in an End Site
  CHECK(b.skeleton.max_depth() == 10);  // as the ASF: End Sites are not a level
  CHECK(b.dofs() == 96);
  CHECK(b.frames() == 994);
  CHECK(b.fps == 120.0);
  CHECK(b.skeleton.bones[0].name == "Hips");
  CHECK(b.columns[0].name == "Hips.TX");
  CHECK(b.columns[3].dof == DofKind::rz);  // "Zrotation Yrotation Xrotation"
  CHECK(b.X(0, 0) == Approx(5.2300f));
}

TEST_CASE("line endings: CRLF, LF and mixed read the same", "[motion][eol]") {
  std::string asf = read_text_file(data_file("02.asf"), 1 << 20);
  std::string amc = read_text_file(data_file("02_03.amc"), 1 << 20);
  REQUIRE(asf.find("\r\n") != std::string::npos);  // CMU distributes CRLF
  auto to_lf = [](std::string s) {
    std::string o;
    for (char c : s)
      if (c != '\r') o += c;
    return o;
  };
  auto mixed = [](std::string s) {  // drop every other CR
    std::string o;
    bool drop = false;
    for (char c : s) {
      if (c == '\r' && (drop = !drop)) continue;
      o += c;
    }
    return o;
  };
  Skeleton s1 = parse_asf(asf, "crlf.asf"), s2 = parse_asf(to_lf(asf), "lf.asf"), s3 = parse_asf(mixed(asf), "mixed.asf");
  CHECK(s1.layout_hash() == s2.layout_hash());
  CHECK(s1.layout_hash() == s3.layout_hash());
  Motion a = parse_amc(amc, "crlf.amc", s1), b = parse_amc(to_lf(amc), "lf.amc", s2), c = parse_amc(mixed(amc), "m.amc", s3);
  CHECK(a.X == b.X);
  CHECK(a.X == c.X);
  std::string bvh = read_text_file(data_file("131_01.bvh"), 1 << 22);
  Motion v1 = parse_bvh(bvh, "mixed.bvh"), v2 = parse_bvh(to_lf(bvh), "lf.bvh");
  CHECK(v1.X == v2.X);
}

namespace {
int read_all_amc(const std::filesystem::path& dir) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".amc") continue;
    INFO(e.path().string());
    Motion m = read_motion(e.path());
    CHECK(m.dofs() == 62);
    CHECK(m.frames() > 100);
    ++files;
  }
  return files;
}
}  // namespace

TEST_CASE("every CMU clip of data/ reads", "[motion]") { CHECK(read_all_amc(bap::test::data_dir()) == 7); }

// The shared corpus is part of the checkout's setup (../shared, as the cluster tests): missing, it fails.
TEST_CASE("every CMU trial of the shared corpus reads", "[motion][shared]") {
  const auto shared = bap::test::shared_cmu_dir();
  if (shared.empty()) FAIL("../shared/data/cmu is missing beside the checkout (the shared corpus: 17 CMU trials)");
  CHECK(read_all_amc(shared) == 17);
}
