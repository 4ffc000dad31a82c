#include <catch2/catch.hpp>

#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("resample 120 → 33 fps keeps the frames at k/33 s", "[resample]") {
  Motion m = read_motion(bap::test::data_file("02_03.amc"));
  Motion r = resample(m, 33);
  CHECK(r.fps == 33);
  // frames at t = k/33 while t < 173/120: k ≤ floor(172·33/120) = 47
  CHECK(r.frames() == 48);
  CHECK(r.X.row(1) == m.X.row(3));   // 120/33 = 3.64
  CHECK(r.X.row(11) == m.X.row(40)); // 11·120/33 = 40
  CHECK_THROWS_AS(resample(m, 240), UsageError);
  CHECK_THROWS_AS(resample(m, 0), UsageError);
}

TEST_CASE("trim keeps A:B", "[resample]") {
  Motion m = read_motion(bap::test::data_file("02_03.amc"));
  auto [a, b] = parse_frame_range("10:20", m.frames());
  Motion t = trim(m, a, b);
  CHECK(t.frames() == 11);
  CHECK(t.first_frame == 10);
  CHECK(t.X.row(0) == m.X.row(9));
  CHECK(parse_frame_range(":5", 100) == std::pair<Eigen::Index, Eigen::Index>{0, 5});
  CHECK(parse_frame_range("90:", 100) == std::pair<Eigen::Index, Eigen::Index>{89, 100});
  CHECK_THROWS_AS(parse_frame_range("5:200", 100), UsageError);
  CHECK_THROWS_AS(parse_frame_range("x", 100), UsageError);
}
