// The size model (eq. 2–5) and the bytes the encoder writes.
#include <catch2/catch.hpp>

#include <cstring>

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

namespace {

// FORMAT.md's layout, written out here: the 60-byte header, I (4m), the stored order (2m), then per
// segment c1 (4), the table (4·2^b), the float columns (4·FDF·r) and the indices, then the 4-byte
// checksum. Independent of size_model and of the encoder's SizeBreakdown.
std::size_t layout_bytes(std::size_t n, std::size_t m, std::size_t fdf, int bits, std::size_t nd, bool packed,
                         bool ordered) {
  const std::size_t rows = n - 1;
  std::size_t bytes = 60 + 4 * m + (ordered ? 2 * m : 0);
  for (std::size_t row0 = 0; row0 < rows; row0 += nd) {
    const std::size_t r = std::min(nd, rows - row0);
    const std::size_t values = r * (m - fdf);
    bytes += 4 + (std::size_t{4} << bits) + 4 * fdf * r +
             (packed ? (values * static_cast<std::size_t>(bits) + 7) / 8 : values * (bits <= 8 ? 1 : 2));
  }
  return bytes + 4;
}

// T of eq. 2–4 with c1 = 4, summed over the true segments (the last holds the remaining rows).
std::size_t eq4_T(std::size_t n, std::size_t m, std::size_t fdf, int bits, std::size_t nd) {
  const std::size_t rows = n - 1, segs = (rows + nd - 1) / nd;
  const std::size_t index = static_cast<std::size_t>((bits + 7) / 8);
  std::size_t t = 4 * m;
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t r = k + 1 < segs ? nd : rows - (segs - 1) * nd;
    t += 4 * (std::size_t{1} << bits) + 4 + r * (4 * fdf + index * (m - fdf));
  }
  return t;
}

std::uint32_t u32_at(const std::vector<std::byte>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

}  // namespace

TEST_CASE("the file size equals T (eq. 2–4) plus the fixed overhead, computed from FORMAT.md", "[bapindex][size]") {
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
            p.fdf_order = fdf == 6 ? FdfOrder::level : FdfOrder::file;
            const Encoded e = encode(mo, p);
            const std::size_t f = static_cast<std::size_t>(fdf), d = static_cast<std::size_t>(nd);
            INFO(name << " b=" << bits << " FDF=" << fdf << " nd=" << nd << " pack=" << pack);
            REQUIRE(e.bytes.size() == layout_bytes(n, m, f, bits, d, pack, fdf == 6));
            if (!pack && fdf != 6) REQUIRE(e.bytes.size() == eq4_T(n, m, f, bits, d) + 64);
            // The segments lie where the layout says: each starts with c1 = rows | b << 24.
            std::size_t at = 60 + 4 * m + (fdf == 6 ? 2 * m : 0);
            for (std::size_t row0 = 0; row0 < n - 1; row0 += d) {
              const std::size_t r = std::min(d, n - 1 - row0), values = r * (m - f);
              REQUIRE(u32_at(e.bytes, at) == (r | static_cast<std::size_t>(bits) << 24));
              at += 4 + (std::size_t{4} << bits) + 4 * f * r +
                    (pack ? (values * static_cast<std::size_t>(bits) + 7) / 8 : values * (bits <= 8 ? 1 : 2));
            }
            REQUIRE(at + 4 == e.bytes.size());
          }
  }
}

TEST_CASE("the QCP search's T is eq. 2–4 as written in the test", "[bapindex][size]") {
  const Motion& mo = test::clip("16_05");
  const std::size_t n = static_cast<std::size_t>(mo.frames()), m = static_cast<std::size_t>(mo.dofs());
  for (int bits : {4, 8, 10})
    for (std::size_t fdf : {0, 6, 62})
      for (std::size_t nd : {std::size_t{30}, std::size_t{77}, n - 1}) {
        Shape s;
        s.n = n;
        s.m = m;
        s.fdf = fdf;
        s.bits = bits;
        s.nd = nd;
        INFO("b=" << bits << " FDF=" << fdf << " nd=" << nd);
        CHECK(size_model(s, kSegmentOverheadBytes) == eq4_T(n, m, fdf, bits, nd));
        CHECK(file_bytes(s) == layout_bytes(n, m, fdf, bits, nd, false, false));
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
