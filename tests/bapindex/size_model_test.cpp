// The size model (eq. 2–5) and the bytes the encoder writes.
#include <catch2/catch.hpp>

#include "bapindex_helpers.h"

using namespace bap;
using namespace bap::bapindex;

TEST_CASE("eq. 5: the model alone gives the paper's 9,642 bytes", "[bapindex][size]") {
  Shape s;
  s.n = 136;
  s.m = 62;
  s.fdf = 0;
  s.bits = 8;
  s.nd = 136;
  // ⌈135/136⌉ = 1 segment: 4·2^8 + 0 + 135·62 + 4·62 on the true n − 1 = 135 rows of d, c1 = 0.
  CHECK(size_model(s, 0) == 9642);
  CHECK(raw_bytes(136, 62) == 33728);
  // The printed eq. 4 counts n rows; the true row count is one less.
  CHECK(paper_size_model(136, 62, 0, 8, 136, 0) == 9642 + 62);
  // The real format adds c1 per segment and a fixed overhead.
  CHECK(file_bytes(s) == 9642 + kSegmentOverheadBytes + kFileOverheadBytes);
}

TEST_CASE("the file size equals the model plus the fixed overhead over a grid of QCPs", "[bapindex][size]") {
  for (const char* name : {"02_03", "16_05"}) {
    const Motion& mo = test::clip(name);
    const std::size_t n = static_cast<std::size_t>(mo.frames()), m = static_cast<std::size_t>(mo.dofs());
    for (int bits : {1, 3, 8, 9, 16})
      for (int fdf : {0, 1, 6, 31, 61, 62})
        for (int nd : {1, 7, 30, 100, static_cast<int>(n) - 1, static_cast<int>(n)})
          for (bool pack : {false, true}) {
            if (bits == 16 && nd < 30) continue;  // 256 KiB tables per segment: slow, nothing new
            Params p;
            p.fdf = fdf;
            p.bits = bits;
            p.nd = nd;
            p.pack = pack;
            const Encoded e = encode(mo, p);
            const Shape s = shape_of(p, n, m);
            INFO(name << " b=" << bits << " FDF=" << fdf << " nd=" << nd << " pack=" << pack);
            REQUIRE(e.bytes.size() == size_model(s, kSegmentOverheadBytes) + kFileOverheadBytes);
            REQUIRE(e.size.total() == e.bytes.size());
            REQUIRE(e.size.float_columns == 4 * static_cast<std::size_t>(fdf) * (n - 1));
          }
  }
}

TEST_CASE("packing at b < 8 is smaller by the model's packed variant", "[bapindex][size]") {
  const Motion& mo = test::clip("02_01");
  const std::size_t n = static_cast<std::size_t>(mo.frames());
  Params p;
  p.fdf = 6;
  p.bits = 4;
  p.nd = 60;
  const std::size_t bytes8 = encode(mo, p).bytes.size();
  p.pack = true;
  const Encoded packed = encode(mo, p);
  // 4 bits per index: half a byte each, rounded up once per segment.
  const std::size_t segs = (n - 2) / 60 + 1;
  std::size_t expect = 0;
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t rows = k + 1 < segs ? 60 : (n - 1) - 60 * (segs - 1);
    expect += (rows * 56 * 4 + 7) / 8;
  }
  CHECK(packed.size.payload == expect);
  CHECK(packed.bytes.size() < bytes8);
}
