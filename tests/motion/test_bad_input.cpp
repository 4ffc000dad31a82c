// Every reader rejects bad input with file:line: reason, never a crash or a wrong result.
#include <catch2/catch.hpp>
#include <string>

#include "base/error.h"
#include "codecs/motion/io.h"

using namespace bap;

namespace {

const char* kAsf =
    ":version 1.10\n:name tiny\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
    ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n   orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n     id 1\n     name thigh\n     direction 0 -1 0\n     length 10\n     axis 0 0 20 XYZ\n"
    "    dof rx ry rz\n    limits (-160.0 20.0)\n           (-70.0 70.0)\n           (-60.0 70.0)\n  end\n"
    "  begin\n     id 2\n     name shin\n     direction 0 -1 0\n     length 8\n     axis 0 0 0 XYZ\n"
    "    dof rx\n    limits (-10 170)\n  end\n"
    ":hierarchy\n  begin\n    root thigh\n    thigh shin\n  end\n";

const char* kAmc =
    "#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
    "1\nroot 1 2 3 4 5 6\nthigh 10 20 30\nshin 40\n"
    "2\nroot 1.5 2 3 4 5 6\nthigh 11 20 30\nshin 41\n";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto p = s.find(from);
  REQUIRE(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

// Runs `f`, expects an InputError whose text starts with "name:line:" and contains `needle`.
template <class F>
void expect_error(F f, const std::string& where, const std::string& needle) {
  try {
    f();
    FAIL("no error raised; expected " << where << " " << needle);
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).rfind(where, 0) == 0);
    CHECK(std::string(e.what()).find(needle) != std::string::npos);
  }
}

const char* kBvh =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT Knee\n\t{\n\t\tOFFSET 0 -5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -4 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 2\nFrame Time: .0333333\n"
    "1 2 3 0 0 0 10 20 30\n1 2 3 0 0 90 10 20 30\n";

}  // namespace

TEST_CASE("the tiny fixtures parse", "[bad-input]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  REQUIRE(s.bones.size() == 3);
  Motion m = parse_amc(kAmc, "tiny.amc", s);
  CHECK(m.frames() == 2);
  CHECK(m.dofs() == 10);
  CHECK(m.X(1, 6) == 11.0f);
  Motion b = parse_bvh(kBvh, "tiny.bvh");
  CHECK(b.frames() == 2);
  CHECK(b.fps == 30);
  CHECK(b.dofs() == 9);
}

TEST_CASE("ASF: truncated file", "[bad-input][asf]") {
  std::string t(kAsf);
  t = t.substr(0, t.find("  end\n  begin\n     id 2"));
  expect_error([&] { parse_asf(t, "cut.asf"); }, "cut.asf:", "truncated");
}

TEST_CASE("ASF: missing :bonedata", "[bad-input][asf]") {
  std::string t(kAsf);
  t = t.substr(0, t.find(":bonedata"));
  expect_error([&] { parse_asf(t, "nobones.asf"); }, "nobones.asf:", "missing :bonedata");
}

TEST_CASE("ASF: unknown and duplicated bones", "[bad-input][asf]") {
  expect_error([&] { parse_asf(replace(kAsf, "thigh shin\n", "thigh calf\n"), "u.asf"); }, "u.asf:36:",
               "unknown bone 'calf'");
  expect_error([&] { parse_asf(replace(kAsf, "name shin", "name thigh"), "d.asf"); }, "d.asf:", "duplicated bone 'thigh'");
}

TEST_CASE("ASF: non-numeric, NaN and Inf values", "[bad-input][asf]") {
  expect_error([&] { parse_asf(replace(kAsf, "length 10", "length ten"), "n.asf"); }, "n.asf:17:", "not a finite number");
  expect_error([&] { parse_asf(replace(kAsf, "length 10", "length nan"), "n.asf"); }, "n.asf:17:", "not a finite number");
  expect_error([&] { parse_asf(replace(kAsf, "direction 0 -1 0", "direction 0 inf 0"), "n.asf"); }, "n.asf:16:",
               "not a finite number");
}

TEST_CASE("AMC: a frame with too few or too many values", "[bad-input][amc]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  expect_error([&] { parse_amc(replace(kAmc, "thigh 10 20 30", "thigh 10 20"), "few.amc", s); }, "few.amc:6:",
               "has 2 values, its ASF dof line has 3");
  expect_error([&] { parse_amc(replace(kAmc, "shin 40", "shin 40 50"), "many.amc", s); }, "many.amc:7:",
               "has 2 values");
}

TEST_CASE("AMC: non-numeric, NaN and Inf", "[bad-input][amc]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  expect_error([&] { parse_amc(replace(kAmc, "shin 40", "shin forty"), "x.amc", s); }, "x.amc:7:", "not a finite number");
  expect_error([&] { parse_amc(replace(kAmc, "shin 40", "shin NaN"), "x.amc", s); }, "x.amc:7:", "not a finite number");
  expect_error([&] { parse_amc(replace(kAmc, "shin 41", "shin -inf"), "x.amc", s); }, "x.amc:11:", "not a finite number");
  expect_error([&] { parse_amc(replace(kAmc, "shin 41", "shin 1e300"), "x.amc", s); }, "x.amc:11:", "does not fit a float");
}

TEST_CASE("AMC: frame numbers out of order", "[bad-input][amc]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  expect_error([&] { parse_amc(replace(kAmc, "\n2\n", "\n3\n"), "o.amc", s); }, "o.amc:8:", "out of order");
}

TEST_CASE("AMC: unknown and duplicated bones, and an AMC that does not fit the ASF", "[bad-input][amc]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  expect_error([&] { parse_amc(replace(kAmc, "shin 40", "foot 40"), "u.amc", s); }, "u.amc:7:", "unknown bone 'foot'");
  expect_error([&] { parse_amc(replace(kAmc, "shin 40", "thigh 1 2 3"), "d.amc", s); }, "d.amc:7:", "given twice");
  // A real CMU AMC against the tiny skeleton: the first bone line names a bone tiny.asf lacks.
  std::string cmu = "#!OML:ASF x\n:FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 4 5 6\nlowerback 1 2 3\n";
  expect_error([&] { parse_amc(cmu, "cmu.amc", s); }, "cmu.amc:6:", "unknown bone 'lowerback'");
}

TEST_CASE("AMC: truncated file (last frame incomplete) and empty file", "[bad-input][amc]") {
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  std::string t(kAmc);
  t = t.substr(0, t.rfind("shin 41"));
  expect_error([&] { parse_amc(t, "cut.amc", s); }, "cut.amc:8:", "frame 2 is incomplete: no values for shin");
  expect_error([&] { parse_amc("#!OML:ASF x\n:FULLY-SPECIFIED\n", "empty.amc", s); }, "empty.amc:", "no frames");
  expect_error([&] { parse_amc("#x\nroot 1 2 3 4 5 6\n", "noframe.amc", s); }, "noframe.amc:2:", "before the first frame");
}

TEST_CASE("BVH: channel counts that do not match, and truncation", "[bad-input][bvh]") {
  expect_error([&] { parse_bvh(replace(kBvh, "1 2 3 0 0 90 10 20 30", "1 2 3 0 0 90 10 20"), "c.bvh"); }, "c.bvh:20:",
               "has 8 values, the HIERARCHY declares 9 channels");
  expect_error([&] { parse_bvh(replace(kBvh, "Frames: 2", "Frames: 3"), "t.bvh"); }, "t.bvh:", "declares 3 frames");
  expect_error([&] { parse_bvh(replace(kBvh, "CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"), "w.bvh"); }, "w.bvh:9:",
               "unknown channel");
  std::string cut(kBvh);
  expect_error([&] { parse_bvh(cut.substr(0, cut.find("End Site")), "h.bvh"); }, "h.bvh:", "truncated");
  expect_error([&] { parse_bvh(replace(kBvh, "JOINT Knee", "JOINT Hips"), "dup.bvh"); }, "dup.bvh:6:", "duplicated joint");
}

TEST_CASE("BVH: an absurd Frames: claim is checked against the data, not allocated", "[bad-input][bvh]") {
  expect_error([&] { parse_bvh(replace(kBvh, "Frames: 2", "Frames: 9000000000000000"), "big.bvh"); }, "big.bvh:",
               "declares 9000000000000000 frames but the file holds 2");
  expect_error([&] { parse_bvh(replace(kBvh, "1 2 3 0 0 0 10 20 30", "1 2 nan 0 0 0 10 20 30"), "nan.bvh"); },
               "nan.bvh:19:", "not a finite number");
}

TEST_CASE("parsers stop at the line-length and file-size limits", "[bad-input][limits]") {
  ReadOptions o;
  o.max_line_bytes = 20;
  Skeleton s = parse_asf(kAsf, "tiny.asf");
  std::string longline = replace(kAmc, "shin 40", "shin 40" + std::string(30, ' '));
  expect_error([&] { parse_amc(longline, "long.amc", s, o); }, "long.amc:7:", "above the limit of 20");
  ReadOptions small;
  small.max_file_bytes = 100;
  expect_error([&] { parse_asf(kAsf, "big.asf", small); }, "big.asf:", "above the limit of 100");
  std::string nul = replace(kAmc, "shin 40", std::string("shin 4\0", 7));
  expect_error([&] { parse_amc(nul, "nul.amc", s); }, "nul.amc:7:", "NUL byte");
}
