// Corrupt, truncated and crafted .bai files: each gets an InputError naming the file and the byte.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cstring>

#include "bapindex_helpers.h"
#include "base/checksum.h"
#include "base/error.h"

using namespace bap;
using namespace bap::bapindex;

namespace {

Encoded sample(int bits = 8, bool pack = false) {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.fdf = 6;
  p.bits = bits;
  p.nd = 60;
  p.pack = pack;
  return encode(mo, p);
}

template <class T>
void poke(std::vector<std::byte>& b, std::size_t off, T v) {
  std::memcpy(b.data() + off, &v, sizeof(T));
}

// Re-seals a crafted file so only the check under test can fire.
void reseal(std::vector<std::byte>& b) {
  const std::uint32_t c = container_checksum(std::span(b).first(b.size() - 4));
  poke(b, b.size() - 4, c);
}

// Decodes `bytes` into a right-sized matrix and returns the InputError's message ("" if none).
std::string decode_error(const std::vector<std::byte>& bytes, Eigen::Index n = 173, Eigen::Index m = 62) {
  MotionMatrix X(n, m);
  try {
    decode(bytes, X, "bad.bai");
  } catch (const InputError& e) {
    CHECK(e.file() == "bad.bai");
    CHECK(e.where() == InputError::Where::byte);
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a truncated file is refused at every length", "[bapindex][bad]") {
  const Encoded e = sample();
  for (std::size_t len : {std::size_t{0}, std::size_t{3}, std::size_t{10}, std::size_t{59}, std::size_t{60},
                          std::size_t{307}, e.bytes.size() / 2, e.bytes.size() - 1}) {
    std::vector<std::byte> cut(e.bytes.begin(), e.bytes.begin() + static_cast<std::ptrdiff_t>(len));
    INFO("length " << len);
    CHECK_THAT(decode_error(cut), Catch::Contains("truncated"));
    CHECK_THROWS_AS(stream_info(cut, "bad.bai"), InputError);
  }
  std::vector<std::byte> longer = e.bytes;
  longer.push_back(std::byte{0});
  CHECK_THAT(decode_error(longer), Catch::Contains("unexpected bytes"));
}

TEST_CASE("a flipped byte anywhere fails the checksum or a header check", "[bapindex][bad]") {
  const Encoded e = sample();
  for (std::size_t off = 0; off < e.bytes.size(); off += 97) {
    std::vector<std::byte> b = e.bytes;
    b[off] ^= std::byte{0x10};
    INFO("offset " << off);
    CHECK_FALSE(decode_error(b).empty());
  }
  std::vector<std::byte> b = e.bytes;
  b[5000] ^= std::byte{1};  // inside the indices
  CHECK_THAT(decode_error(b), Catch::Contains("checksum mismatch"));
}

TEST_CASE("an index outside the table's range is refused", "[bapindex][bad]") {
  for (int bits : {5, 12}) {
    const Encoded e = sample(bits);
    std::vector<std::byte> b = e.bytes;
    // First segment's indices start after the header, I, c1, the table and 60 rows × 6 floats.
    const std::size_t at = kHeaderFixedBytes + 4 * 62 + kSegmentOverheadBytes + (4u << bits) + 60 * 6 * 4 + 10 * (bits > 8 ? 2 : 1);
    if (bits > 8) poke<std::uint16_t>(b, at, 0xffff);
    else b[at] = std::byte{200};
    reseal(b);
    INFO("b = " << bits);
    const std::string msg = decode_error(b);
    CHECK_THAT(msg, Catch::Contains("outside the table's range"));
    std::string where = std::to_string(at);
    where.insert(0, "byte ");
    CHECK_THAT(msg, Catch::Contains(where));
  }
}

TEST_CASE("a header with absurd n, m, b or nd is refused before allocating", "[bapindex][bad]") {
  const Encoded e = sample();
  struct Case {
    std::size_t off;
    std::uint32_t value;
    int width;
    const char* says;
  };
  for (const Case& c : {Case{8, 0xffffffffu, 4, "absurd frame count"}, Case{8, 0, 4, "absurd frame count"},
                        Case{12, 1u << 30, 4, "absurd dof count"}, Case{12, 0, 4, "absurd dof count"},
                        Case{16, 63, 4, "exceeds m"}, Case{20, 0, 4, "absurd segment length"},
                        Case{24, 0, 1, "absurd b"}, Case{24, 17, 1, "absurd b"}, Case{24, 255, 1, "absurd b"},
                        Case{25, 7, 1, "unknown table mode"}, Case{6, 0x80, 2, "unknown flags"},
                        Case{8, 1u << 20, 4, "truncated"}}) {
    std::vector<std::byte> b = e.bytes;
    if (c.width == 4) poke<std::uint32_t>(b, c.off, c.value);
    else if (c.width == 2) poke<std::uint16_t>(b, c.off, static_cast<std::uint16_t>(c.value));
    else b[c.off] = static_cast<std::byte>(c.value);
    reseal(b);
    INFO("offset " << c.off << " value " << c.value);
    CHECK_THAT(decode_error(b), Catch::Contains(c.says));
    CHECK_THROWS_AS(stream_info(b, "bad.bai"), InputError);
  }
}

TEST_CASE("a version mismatch or a foreign magic is refused", "[bapindex][bad]") {
  std::vector<std::byte> b = sample().bytes;
  for (std::uint16_t v : {0, 3, 0xffff}) {
    poke<std::uint16_t>(b, 4, v);
    reseal(b);
    CHECK_THAT(decode_error(b), Catch::Contains(fmt::format("unsupported BAP-Indexing version {}", v)));
  }
  b = sample().bytes;
  poke<std::uint32_t>(b, 0, 0x3134504du);
  CHECK_THAT(decode_error(b), Catch::Contains("not a BAP-Indexing stream"));
}

TEST_CASE("a non-finite table entry and a bad segment word are refused", "[bapindex][bad]") {
  const std::size_t seg0 = kHeaderFixedBytes + 4 * 62;
  std::vector<std::byte> b = sample().bytes;
  poke<float>(b, seg0 + 4 + 4 * 17, std::numeric_limits<float>::quiet_NaN());
  reseal(b);
  CHECK_THAT(decode_error(b), Catch::Contains("table entry 17 is not a finite number"));
  b = sample().bytes;
  poke<std::uint32_t>(b, seg0, 59u | (8u << 24));
  reseal(b);
  CHECK_THAT(decode_error(b), Catch::Contains("segment 0 word"));
}

TEST_CASE("decode refuses an output of the wrong shape", "[bapindex][bad]") {
  const Encoded e = sample();
  MotionMatrix X(172, 62);
  CHECK_THROWS_AS(decode(e.bytes, X, "x.bai"), UsageError);
  MotionMatrix d(173, 62);
  CHECK_THROWS_AS(decode_d(e.bytes, d, "x.bai"), UsageError);
}

TEST_CASE("the header carries the skeleton layout hash", "[bapindex][bad]") {
  // decode_motion (codecs/registry.cpp) compares it with the skeleton it is given.
  const Encoded e = sample();
  CHECK(stream_info(e.bytes, "x.bai").skeleton_hash == test::clip("02_03").skeleton.layout_hash());
  Skeleton s = test::clip("02_03").skeleton;
  s.bones.back().name += "_renamed";
  CHECK(stream_info(e.bytes, "x.bai").skeleton_hash != s.layout_hash());
}
