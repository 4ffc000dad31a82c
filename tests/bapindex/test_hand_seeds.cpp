// The hand-made bapindex fuzz seeds (tests/fuzz/corpus/bapindex/hand-*.bai, written field by field
// from FORMAT.md by tests/fuzz/make_hand_seeds): each decodes to the values worked out here by hand.
#include <catch2/catch.hpp>

#include "bapindex_helpers.h"
#include "base/atomic_file.h"

using namespace bap;
using namespace bap::bapindex;

namespace {

MotionMatrix seed(const char* name) {
  const auto path = test::source_dir() / "tests" / "fuzz" / "corpus" / "bapindex" / name;
  const auto bytes = read_binary_file(path, 1 << 20);
  const StreamInfo info = stream_info(bytes, name);
  MotionMatrix X(info.frames, info.dofs);
  decode(bytes, X, name);
  return X;
}

}  // namespace

TEST_CASE("bapindex hand seed: b = 9, u16 indices up to 511, one row per segment", "[bapindex][seeds]") {
  const MotionMatrix X = seed("hand-b9-u16.bai");
  // table[k] = k − 256; I = (1, −2); rows of d: (511, 0), then (256, 300).
  CHECK(X(0, 0) == 1.0f);
  CHECK(X(0, 1) == -2.0f);
  CHECK(X(1, 0) == 256.0f);
  CHECK(X(1, 1) == -258.0f);
  CHECK(X(2, 0) == 256.0f);
  CHECK(X(2, 1) == -214.0f);
}

TEST_CASE("bapindex hand seed: packed b = 1, the last byte mostly padding", "[bapindex][seeds]") {
  const MotionMatrix X = seed("hand-packed-b1.bai");
  // table (−1, 2); I = (0, 0.5, −0.5); index rows 101, 001, 111.
  const float want[4][3] = {{0, 0.5f, -0.5f}, {2, -0.5f, 1.5f}, {1, -1.5f, 3.5f}, {3, 0.5f, 5.5f}};
  for (int t = 0; t < 4; ++t)
    for (int c = 0; c < 3; ++c) CHECK(X(t, c) == want[t][c]);
}

TEST_CASE("bapindex hand seed: FDF = m, floats only", "[bapindex][seeds]") {
  const MotionMatrix X = seed("hand-fdf-all.bai");
  CHECK(X(0, 0) == 1.5f);
  CHECK(X(1, 1) == -3.25f);
  CHECK(X(2, 0) == 1e30f);
  CHECK(X(2, 1) == -1e-30f);
}

TEST_CASE("bapindex hand seed: a stored column order moves values back to the motion's columns",
          "[bapindex][seeds]") {
  const MotionMatrix X = seed("hand-column-order.bai");
  // Stream columns (2, 1, 0); I = (30, 20, 10) in stream order; stream column 0 is a float column.
  const float want[3][3] = {{10, 20, 30}, {18, 16, 31}, {18, 15, 32}};
  for (int t = 0; t < 3; ++t)
    for (int c = 0; c < 3; ++c) CHECK(X(t, c) == want[t][c]);
}
