// --fdf-order level: the stream's column order (columns sorted by level, stable, root first), its
// round trip and its validation.
#include <catch2/catch.hpp>

#include <cstring>

#include "bapindex_helpers.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/metrics.h"

using namespace bap;
using namespace bap::bapindex;

namespace {
std::uint16_t u16_at(const std::vector<std::byte>& b, std::size_t off) {
  std::uint16_t v;
  std::memcpy(&v, b.data() + off, 2);
  return v;
}
void reseal(std::vector<std::byte>& b) {
  const std::uint32_t c = container_checksum(std::span(b).first(b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &c, 4);
}
}  // namespace

TEST_CASE("level order: the stored order sorts columns by level, stable, root first", "[bapindex][order]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.fdf = 12;
  p.fdf_order = FdfOrder::level;
  const Encoded e = encode(mo, p);
  const std::size_t at = kHeaderFixedBytes + 4 * 62;
  std::vector<std::uint16_t> order(62);
  for (std::size_t j = 0; j < 62; ++j) order[j] = u16_at(e.bytes, at + 2 * j);
  // Independently of column_order(): by level, and within a level by file position.
  for (std::size_t j = 1; j < 62; ++j) {
    const Column& a = mo.columns[order[j - 1]];
    const Column& b = mo.columns[order[j]];
    INFO(j);
    CHECK((a.level < b.level || (a.level == b.level && order[j - 1] < order[j])));
  }
  CHECK(order[0] == 0);  // root TX first
  std::vector<bool> seen(62, false);
  for (auto c : order) seen[c] = true;
  CHECK(std::all_of(seen.begin(), seen.end(), [](bool v) { return v; }));
  // The paper's reading puts FDF 7..22 on leg columns; level order keeps the spine first.
  CHECK(mo.columns[order[11]].level <= 3);
  CHECK(e.bytes.size() == file_bytes(shape_of(p, 173, 62)));
  CHECK(e.bytes.size() == encode(mo, Params{.fdf = 12}).bytes.size() + 2 * 62);
}

TEST_CASE("level order round-trips: lossless at FDF = m, and the float columns are the lowest levels",
          "[bapindex][order]") {
  for (const char* name : {"02_03", "05_02"}) {
    const Motion& mo = test::clip(name);
    Params p;
    p.fdf_order = FdfOrder::level;
    p.fdf = static_cast<int>(mo.dofs());
    p.nd = 50;
    MotionMatrix X = test::decode_X(encode(mo, p), std::size_t(mo.frames()), std::size_t(mo.dofs()));
    INFO(name);
    CHECK((X.array() == mo.X.array()).all());
    // FDF = 14: exactly the stored first 14 columns come back bit for bit (float columns hold X).
    p.fdf = 14;
    const Encoded e = encode(mo, p);
    X = test::decode_X(e, std::size_t(mo.frames()), std::size_t(mo.dofs()));
    for (std::size_t j = 0; j < 62; ++j) {
      const std::uint16_t c = u16_at(e.bytes, kHeaderFixedBytes + 4 * 62 + 2 * j);
      const bool exact = (X.col(c).array() == mo.X.col(c).array()).all();
      if (j < 14) CHECK(exact);
    }
    // Every decoder path agrees with scalar on the ordered stream.
    MotionMatrix ref(X.rows(), X.cols());
    DecodeOptions scalar;
    scalar.path = DecoderPath::scalar;
    decode(e.bytes, ref, "o.bai", scalar);
    CHECK(std::memcmp(ref.data(), X.data(), std::size_t(X.size()) * 4) == 0);
  }
}

TEST_CASE("a column order that is not a permutation is refused at its byte", "[bapindex][order][bad]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.fdf = 6;
  p.fdf_order = FdfOrder::level;
  const Encoded e = encode(mo, p);
  const std::size_t at = kHeaderFixedBytes + 4 * 62;
  MotionMatrix X(173, 62);
  for (auto [j, v] : {std::pair<std::size_t, std::uint16_t>{5, 62}, {7, 0xffff}, {3, 0}}) {
    std::vector<std::byte> b = e.bytes;
    std::memcpy(b.data() + at + 2 * j, &v, 2);
    reseal(b);
    INFO("entry " << j << " = " << v);
    try {
      decode(b, X, "bad.bai");
      FAIL("accepted");
    } catch (const InputError& err) {
      CHECK(std::string(err.what()).find("not a permutation") != std::string::npos);
      // a duplicate is found where it repeats: entry 3 = 0 duplicates entry 0 (root TX)
      CHECK(err.position() == at + 2 * j);
    }
  }
  CHECK_THROWS_AS(parse_options({{"fdf-order", "depth"}}), UsageError);
  CHECK(parse_options({{"fdf-order", "level"}}).fdf_order == FdfOrder::level);
}
