// The hand-made mpeg4-fast fuzz seeds (tests/fuzz/corpus/mpeg4-fast/hand-*.m4f, written field by
// field from FORMAT.md by tests/fuzz/make_hand_seeds, with its own range coder): each decodes to the
// values its levels and steps give, worked out here by hand.
#include <catch2/catch.hpp>

#include <numbers>

#include "base/atomic_file.h"
#include "mpeg4_test_util.h"

using namespace bap;

namespace {

MotionMatrix seed(const char* name) {
  const auto path = bap::test::source_dir() / "tests" / "fuzz" / "corpus" / "mpeg4-fast" / name;
  const auto bytes = read_binary_file(path, 1 << 20);
  REQUIRE(mpeg4::stream_info(bytes, name).codec == "mpeg4-fast");
  return bap::test::decode_fresh(bytes, name);
}

// FORMAT.md step 4: value = float(double(recon) · f), f = 1e-5·180/π (rotations) or 1e-5 (translations).
float rot(std::int64_t u) { return static_cast<float>(static_cast<double>(u) * (1e-5 * (180.0 / std::numbers::pi))); }
float tr(std::int64_t u) { return static_cast<float>(static_cast<double>(u) * 1e-5); }

}  // namespace

TEST_CASE("mpeg4-fast hand seed: one frame, I-row values at ±(2^29 − 1)", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-one-frame.m4f");
  REQUIRE(X.rows() == 1);
  REQUIRE(X.cols() == 6);
  const std::int64_t big = (std::int64_t{1} << 29) - 1;
  CHECK(X(0, 0) == tr(big));
  CHECK(X(0, 1) == tr(-big));
  CHECK(X(0, 2) == 0.0f);
  CHECK(X(0, 3) == rot(31416));
  CHECK(X(0, 4) == rot(-31416));
  CHECK(X(0, 5) == rot(1));
}

TEST_CASE("mpeg4-fast hand seed: every frame an I-frame, no payload", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-only-iframes.m4f");
  REQUIRE(X.rows() == 4);
  const std::int64_t rows[4][2] = {{0, 5}, {100, -5}, {-7, 1 << 20}, {3, 3}};
  for (int t = 0; t < 4; ++t) {
    CHECK(X(t, 0) == rot(rows[t][0]));
    CHECK(X(t, 1) == tr(rows[t][1]));
  }
}

TEST_CASE("mpeg4-fast hand seed: escapes only, raw values over 16 bits", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-escapes.m4f");
  REQUIRE(X.rows() == 4);
  // Column 0, step 16: Q = −64, 40000, −1 → recon −1024, 638976, 638960.
  CHECK(X(1, 0) == rot(-1024));
  CHECK(X(2, 0) == rot(638976));
  CHECK(X(3, 0) == rot(638960));
  // Column 1, step 1: Q = 1, −40001, 32768 → recon 1, −40000, −7232.
  CHECK(X(1, 1) == tr(1));
  CHECK(X(2, 1) == tr(-40000));
  CHECK(X(3, 1) == tr(-7232));
}

TEST_CASE("mpeg4-fast hand seed: range minimum −2^20, 4095 symbols, step 65535", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-alphabet-edges.m4f");
  // Column 0, step 1: symbols 0 and 4094 of min −2^20 → Q = −1048576, −1044482.
  CHECK(X(1, 0) == tr(-1048576));
  CHECK(X(2, 0) == tr(-1048576 - 1044482));
  // Column 1, step 65535: Q = 1 twice.
  CHECK(X(1, 1) == rot(65535));
  CHECK(X(2, 1) == rot(131070));
}

TEST_CASE("mpeg4-fast hand seed: models and coder restart at each I-frame", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-model-reset.m4f");
  // K = 2: segments {0, 1}, {2, 3}, {4}; each P-frame adds Q = 1 at step 2 to its segment's I row.
  const std::int64_t want[5] = {10, 12, 20, 22, 30};
  for (int t = 0; t < 5; ++t) CHECK(X(t, 0) == rot(want[t]));
}

TEST_CASE("mpeg4-fast hand seed: a model halves past 16383, then an escape", "[mpeg4][seeds]") {
  const MotionMatrix X = seed("hand-halving.m4f");
  REQUIRE(X.rows() == 16500);
  // Q = 0 on every P-frame but 16450, whose escaped Q = 5 adds 15 units at step 3.
  CHECK(X(16449, 0) == tr(7));
  CHECK(X(16450, 0) == tr(22));
  CHECK(X(16499, 0) == tr(22));
  CHECK((X.col(0).head(16450).array() == tr(7)).all());
}
