// The guarantee: the measured max joint error, by this test's own FK, never exceeds the bound.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>

#include "bounded/bounded_test_util.h"

using namespace bap;
using namespace bap::test;

TEST_CASE("the test's FK agrees with the library's on real clips (so it can judge the codec)", "[bounded][fk]") {
  for (const char* name : {"02_03", "16_05"}) {
    const Motion& m = bounded_clip(name);
    const auto ours = test_fk(m.skeleton, m.X.topRows(20));
    const JointPositions lib = ForwardKinematics(m.skeleton).positions(m.X.topRows(20));
    double worst = 0;
    for (Eigen::Index t = 0; t < 20; ++t)
      for (Eigen::Index j = 0; j < lib.cols(); ++j)
        worst = std::max(worst, std::abs(lib(t, j) - ours[static_cast<std::size_t>(t)][static_cast<std::size_t>(j)]));
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("max joint error ≤ the bound on every default clip at 0.01, 0.1, 1 and 5 cm", "[bounded][bound]") {
  for (const auto& name : default_clips()) {
    const Motion& m = bounded_clip(name);
    double previous_bytes = 1e300;
    for (double bound : {0.01, 0.1, 1.0, 5.0}) {
      bounded::Params p;
      p.max_error_cm = bound;
      bounded::EncodeReport rep;
      const Encoded e = bounded::encode(m, p, &rep);
      const MotionMatrix back = bounded_decode(e.bytes);
      const double err = test_max_error_cm(m.skeleton, m.X, back);
      INFO(name << " at " << bound << " cm: " << e.bytes.size() << " bytes, measured " << err << " cm");
      CHECK(err <= bound);
      // The verified scale uses the bound: the error is not far below it (no wasted bits) ...
      CHECK(err >= 0.5 * bound);
      // ... and a looser bound never costs more bytes.
      CHECK(static_cast<double>(e.bytes.size()) <= previous_bytes);
      previous_bytes = static_cast<double>(e.bytes.size());
    }
  }
}

TEST_CASE("the bound holds on BVH skeletons (their own joint convention)", "[bounded][bound]") {
  const Motion m = read_bvh(data_file("131_01.bvh"));
  for (double bound : {0.1, 1.0}) {
    bounded::Params p;
    p.max_error_cm = bound;
    const MotionMatrix back = bounded_decode(bounded::encode(m, p).bytes);
    CHECK(test_max_error_cm(m.skeleton, m.X, back) <= bound);
  }
}

TEST_CASE("the bound holds on CMU trials no other test reads, at 0.1 and 1 cm", "[bounded][bound][unseen]") {
  std::vector<std::filesystem::path> files;
  const auto dir = unseen_cmu_dir();
  std::set<std::string> seen(default_clips().begin(), default_clips().end());
  if (!dir.empty()) {
    for (const auto& f : std::filesystem::directory_iterator(dir))
      if (f.path().extension() == ".amc" && !seen.count(f.path().stem().string())) files.push_back(f.path());
  }
  if (files.empty()) {
    // No shared data on this machine: the data/ clips still exercise the property (never a silent pass).
    UNSCOPED_INFO("no unseen CMU trials found (looked for /work/shared/data/cmu): checking data/ clips instead");
    for (const auto& name : default_clips()) files.push_back(data_file(name + ".amc"));
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 5);
  for (const auto& f : files) {
    const Motion m = read_motion(f);
    for (double bound : {0.1, 1.0}) {
      bounded::Params p;
      p.max_error_cm = bound;
      const Encoded e = bounded::encode(m, p);
      const MotionMatrix back = bounded_decode(e.bytes);
      const double err = test_max_error_cm(m.skeleton, m.X, back);
      INFO(f.string() << " at " << bound << " cm: measured " << err << " cm in " << e.bytes.size() << " bytes");
      CHECK(err <= bound);
    }
  }
}

TEST_CASE("without verification the analytic bound alone still holds, at a larger size", "[bounded][bound]") {
  const Motion& m = bounded_clip("02_01");
  bounded::Params p;
  p.max_error_cm = 0.5;
  p.verify = false;
  const Encoded loose = bounded::encode(m, p);
  const double err = test_max_error_cm(m.skeleton, m.X, bounded_decode(loose.bytes));
  CHECK(err <= 0.5);
  p.verify = true;
  const Encoded tight = bounded::encode(m, p);
  CHECK(tight.bytes.size() < loose.bytes.size());
}
