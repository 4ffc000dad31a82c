// One test per fuzzing finding, on the regression input itself (tests/fuzz/regressions/<target>/):
// the error it must now raise, at the place it must name. test_fuzz_inputs.cpp replays the same
// files through the fuzzers' entry points.
#include <catch2/catch.hpp>

#include <string>

#include "base/atomic_file.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;

namespace {

std::string regression(const std::string& target, const std::string& name) {
  return read_text_file(test::source_dir() / "tests" / "fuzz" / "regressions" / target / name, 1 << 20);
}

const Skeleton& skel02() {
  static const Skeleton s = read_asf(test::data_file("02.asf"));
  return s;
}

// Runs f, returns the InputError's text (or a marker when none was thrown).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

// Finding: a frame numbered 9223372036854775807 followed by another frame number overflowed
// `frame + 1` (UBSan: signed integer overflow in parse_amc); numbers beyond int were also
// silently truncated into Motion::first_frame.
TEST_CASE("AMC: frame numbers outside int are refused at their line", "[robustness][finding]") {
  const std::string text = regression("amc", "frame-number-llong-max.amc");
  const std::string msg = error_of([&] { (void)parse_amc(text, "big.amc", skel02()); });
  INFO(msg);
  CHECK(msg == "big.amc:4: frame number 9223372036854775807 is out of range");
  // The largest int still reads, and numbering may start there only if nothing follows past it.
  std::string at_max = text;
  at_max.replace(at_max.find("9223372036854775807"), 19, "2147483647");
  at_max = at_max.substr(0, at_max.rfind("\n5\n") + 1);
  Motion m = parse_amc(at_max, "max.amc", skel02());
  CHECK(m.first_frame == 2147483647);
  CHECK(m.frames() == 1);
}

// Finding: "Frame Time: 1e-320" (a positive subnormal) passed the > 0 check and gave fps = inf,
// which every later duration and resampling step divides by.
TEST_CASE("BVH: a Frame Time too small for a finite frame rate is refused", "[robustness][finding]") {
  const std::string text = regression("bvh", "frame-time-subnormal.bvh");
  const std::string msg = error_of([&] { (void)parse_bvh(text, "tiny.bvh"); });
  INFO(msg);
  CHECK(msg.rfind("tiny.bvh:", 0) == 0);
  CHECK(msg.find("Frame Time 1e-320 is too small to give a frame rate") != std::string::npos);
}

// Finding (fuzz_bvh, 6.5M executions in): "Frame Time: 3308.033" gave fps = 1/3308, which the
// snap-to-integer rounding (meant for ".0083333" → 120) turned into 0. The file is valid and is
// now read with its true rate.
TEST_CASE("BVH: a frame rate below 0.5 fps is kept, not rounded to zero", "[robustness][finding]") {
  const std::string text = regression("bvh", "ok-frame-time-3308s-fps-rounded-to-zero.bvh");
  const Motion m = parse_bvh(text, "slow.bvh");
  CHECK(m.fps == Approx(1.0 / 3308.033).epsilon(1e-12));
  CHECK(m.frames() == 3);
  // The rounding still gives CMU's 120 fps for ".0083333".
  std::string cmu = text;
  cmu.replace(cmu.find("3308.033"), 8, ".0083333");
  CHECK(parse_bvh(cmu, "cmu.bvh").fps == 120.0);
}
