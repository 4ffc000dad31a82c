// Bad input: truncated, corrupt, absurd header sizes. Always an InputError naming the file, never a
// crash, an out-of-bounds read or an allocation sized by the header.
#include <catch2/catch.hpp>

#include <limits>
#include <random>

#include "bounded/bounded_test_util.h"

using namespace bap;
using namespace bap::test;

namespace {
const std::string kFile = "bad.bra";

std::vector<std::byte> good_stream(int nd = 64) {
  Motion m = bounded_clip("16_05");
  m.X = m.X.topRows(150).eval();
  bounded::Params p;
  p.nd = nd;
  p.max_error_cm = 0.05;  // escapes and low bits in use
  return bounded::encode(m, p).bytes;
}

void decode_bytes(const std::vector<std::byte>& bytes) { (void)bounded_decode(bytes, kFile); }

std::string reason_of(const std::vector<std::byte>& bytes) {
  try {
    decode_bytes(bytes);
  } catch (const InputError& e) {
    CHECK(e.file() == kFile);
    return e.reason();
  }
  return "(decoded)";
}

void put_u32(std::vector<std::byte>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
void put_u16(std::vector<std::byte>& b, std::size_t at, std::uint16_t v) { std::memcpy(b.data() + at, &v, 2); }
// The fixed header (62 bytes, through the bone count), then 16_05.asf's 31 bone records of 6 bytes.
constexpr std::size_t kTablesAt = 62 + 6 * 31;
}  // namespace

TEST_CASE("bounded-rans rejects a stream truncated at any length", "[bounded][bad-input]") {
  const auto good = good_stream();
  for (std::size_t len = 0; len < good.size(); len += (len < 200 ? 1 : 37)) {
    std::vector<std::byte> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
    INFO(len);
    REQUIRE_THROWS_AS(decode_bytes(cut), InputError);
  }
}

TEST_CASE("bounded-rans rejects corrupt bytes by checksum, and survives them when resealed", "[bounded][bad-input]") {
  const auto good = good_stream();
  std::mt19937 rng(14);
  int rejected = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto bad = good;
    const std::size_t at = rng() % (bad.size() - 4);
    bad[at] ^= static_cast<std::byte>(1 + rng() % 255);
    CHECK_THROWS_AS(decode_bytes(bad), InputError);  // the XXH32 trailer
    reseal_bra(bad);
    try {
      decode_bytes(bad);  // a body mutation that still decodes is fine: it must not crash
    } catch (const InputError&) {
      ++rejected;
    }
  }
  CHECK(rejected > 150);  // most body corruption breaks the rANS end-state check or a size
}

TEST_CASE("bounded-rans rejects absurd header sizes before allocating", "[bounded][bad-input]") {
  const auto good = good_stream();
  struct Claim {
    std::size_t at;
    std::uint32_t value;
    const char* expect;
  };
  for (const Claim c : {Claim{8, 1u << 31, "absurd frame count"}, Claim{12, 100000, "absurd dof count"},
                        Claim{8, 1u << 26, "absurd size"}, Claim{48, 1, "segment length"},
                        Claim{52, 0xFFFFFFFFu, "segment length"}, Claim{56, 0xFFFFFF00u, "sizes disagree"},
                        Claim{8, 2000000, "do not fit"}, Claim{12, 1, "sizes disagree"}}) {
    auto bad = good;
    put_u32(bad, c.at, c.value);
    reseal_bra(bad);
    const std::string why = reason_of(bad);
    INFO("byte " << c.at << " = " << c.value << ": " << why);
    CHECK(why.find(c.expect) != std::string::npos);
  }
  // A bone count the file cannot hold, none, and one a bone off: each refused by a size check.
  for (const auto& [count, expect] : {std::pair<std::uint16_t, const char*>{0xFFFF, "bone count 65535: its 393210 bytes"},
                                     {0, "bone count 0"}, {32, "sizes disagree"}, {30, "sizes disagree"}}) {
    auto bad = good;
    put_u16(bad, 60, count);
    reseal_bra(bad);
    const std::string why = reason_of(bad);
    INFO("bone count " << count << ": " << why);
    CHECK(why.find(expect) != std::string::npos);
  }
  // A segment that claims more rANS bytes than the payload holds, and one whose sizes shift.
  auto bad = good;
  const std::size_t seg_table = kTablesAt + 62;  // the bone records, then m step codes
  put_u32(bad, seg_table + 4, 0x7FFFFFFFu);
  reseal_bra(bad);
  CHECK(reason_of(bad).find("segment") != std::string::npos);
  bad = good;
  std::uint32_t raw;
  std::memcpy(&raw, bad.data() + seg_table, 4);
  put_u32(bad, seg_table, raw + 2);
  put_u32(bad, seg_table + 4, raw - 2);  // wrong but consistent total
  reseal_bra(bad);
  CHECK_THROWS_AS(decode_bytes(bad), InputError);
}

TEST_CASE("bounded-rans rejects models outside the family and wrong magic", "[bounded][bad-input]") {
  auto bad = good_stream();
  const std::size_t payload = kTablesAt + 62 + 8 * 3;
  bad[payload + 1] = static_cast<std::byte>(0x0C);  // 12 low bits
  reseal_bra(bad);
  CHECK(reason_of(bad).find("bad model") != std::string::npos);
  bad = good_stream();
  bad[payload] = static_cast<std::byte>(40);  // model 40 of 32
  reseal_bra(bad);
  CHECK(reason_of(bad).find("bad model") != std::string::npos);
  bad = good_stream();
  bad[0] = std::byte{'X'};
  CHECK(reason_of(bad).find("is not a bounded-rans stream") != std::string::npos);
}

TEST_CASE("bounded-rans: bad motions and options are refused by the encoder", "[bounded][bad-input]") {
  Motion m = bounded_clip("02_03");
  m.X(3, 7) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(bounded::encode(m, {}), InputError);
  bounded::Params p;
  p.max_error_cm = -1;
  CHECK_THROWS_AS(bounded::encode(bounded_clip("02_03"), p), UsageError);
  p.max_error_cm = 0.5;
  p.nd = 1;
  CHECK_THROWS_AS(bounded::encode(bounded_clip("02_03"), p), UsageError);
}
