// Round trips, table modes, bucketing and the registry entry of BAP-Indexing.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/bucketing.h"
#include "codecs/bapindex/impl/prepare.h"
#include "codecs/codec.h"
#include "base/error.h"
#include "codecs/motion/metrics.h"

using namespace bap;
using namespace bap::bapindex;

namespace bap {
CodecEntry bapindex_codec_entry();  // codecs/bapindex/entry.cpp (the registry's, without linking it)
}

TEST_CASE("lossless when FDF = m, on every default clip", "[bapindex][codec]") {
  for (const auto& name : test::default_clips()) {
    if (name == "131_01") continue;  // the BVH twin of 131_01.amc is read by the motion tests
    const Motion& mo = test::clip(name);
    Params p;
    p.fdf = static_cast<int>(mo.dofs());
    p.nd = 40;
    const MotionMatrix X = test::decode_X(encode(mo, p), std::size_t(mo.frames()), std::size_t(mo.dofs()));
    INFO(name);
    CHECK((X.array() == mo.X.array()).all());
  }
}

TEST_CASE("decoding a file twice gives identical bytes", "[bapindex][codec]") {
  const Motion& mo = test::clip("02_03");
  for (bool pack : {false, true}) {
    Params p;
    p.fdf = 6;
    p.bits = pack ? 5 : 8;
    p.nd = 50;
    p.pack = pack;
    const Encoded e = encode(mo, p);
    const MotionMatrix a = test::decode_X(e, std::size_t(mo.frames()), std::size_t(mo.dofs()));
    const MotionMatrix b = test::decode_X(e, std::size_t(mo.frames()), std::size_t(mo.dofs()));
    CHECK(std::memcmp(a.data(), b.data(), sizeof(float) * std::size_t(a.size())) == 0);
    // Encoding is deterministic too.
    CHECK(encode(mo, p).bytes == e.bytes);
  }
}

TEST_CASE("d only equals the row differences of the decoded X for the indexed columns", "[bapindex][codec]") {
  const Motion& mo = test::clip("35_01");
  for (int bits : {8, 12}) {
    Params p;
    p.fdf = 3;
    p.bits = bits;
    p.nd = 64;
    const Encoded e = encode(mo, p);
    const Eigen::Index n = mo.frames(), m = mo.dofs();
    const MotionMatrix X = test::decode_X(e, std::size_t(n), std::size_t(m));
    MotionMatrix d(n - 1, m);
    decode_d(e.bytes, d, "test.bai");
    // X̂[i] = X̂[i−1] + d̂[i−1] in float, exactly as decode adds.
    for (Eigen::Index i = 1; i < n; ++i)
      for (Eigen::Index c = 3; c < m; ++c) REQUIRE(X(i, c) == X(i - 1, c) + d(i - 1, c));
    for (Eigen::Index i = 1; i < n; ++i)
      for (Eigen::Index c = 0; c < 3; ++c) REQUIRE(d(i - 1, c) == mo.X(i, c) - mo.X(i - 1, c));
  }
}

TEST_CASE("the three table modes on a hand-computed example", "[bapindex][lut]") {
  // d = [[1, 2, 3], [10, 20, 30]] with levels 1, 1, 2; b = 1 and M = 1, so the keys are the values.
  // Six distinct keys into two equal-frequency buckets: {1, 2, 3} and {10, 20, 30}.
  const Motion mo = test::synthetic({{0, 0, 0}, {1, 2, 3}, {11, 22, 33}}, {1, 1, 2});
  auto table_of = [&](TableMode mode, double alpha) {
    Params p;
    p.bits = 1;
    p.rqt = 1;
    p.lut = mode;
    p.alpha = alpha;
    const Encoded e = encode(mo, p);
    MotionMatrix d(2, 3);
    decode_d(e.bytes, d, "example.bai");
    for (int c = 1; c < 3; ++c) {  // one bucket per row here
      REQUIRE(d(0, c) == d(0, 0));
      REQUIRE(d(1, c) == d(1, 0));
    }
    return std::pair<double, double>(d(0, 0), d(1, 0));
  };
  auto [mean0, mean1] = table_of(TableMode::mean, 1);
  CHECK(mean0 == Approx(2.0));  // (1 + 2 + 3) / 3
  CHECK(mean1 == Approx(20.0));
  auto [sel0, sel1] = table_of(TableMode::selective, 1);
  CHECK(sel0 == Approx(1.5));  // level 1 only: (1 + 2) / 2
  CHECK(sel1 == Approx(15.0));
  auto [w0, w1] = table_of(TableMode::weighted, 1);
  CHECK(w0 == Approx(1.8));  // eq. 1, weights 1, 1, 1/2: (1 + 2 + 1.5) / 2.5
  CHECK(w1 == Approx(18.0));
  auto [v0, v1] = table_of(TableMode::weighted, 2);
  CHECK(v0 == Approx((1 + 2 + 0.75) / 2.25));  // weights 1, 1, 1/4
  CHECK(v1 == Approx((10 + 20 + 7.5) / 2.25));
  auto [z0, z1] = table_of(TableMode::weighted, 0);  // α = 0 is the plain mean
  CHECK(z0 == Approx(mean0));
  CHECK(z1 == Approx(mean1));
  auto [h0, h1] = table_of(TableMode::weighted, 60);  // α → ∞ tends to selective
  CHECK(h0 == Approx(sel0));
  CHECK(h1 == Approx(sel1));
}

TEST_CASE("fewer distinct values than 2^b: one bucket each, exact at the RQT resolution", "[bapindex][bucket]") {
  // Differences take only the values 0.5, −0.25, 2 and 0 (exact in float and at M = 4).
  std::vector<std::vector<float>> rows{{0, 0}};
  const float steps[] = {0.5f, -0.25f, 2.0f, 0.0f};
  for (int i = 0; i < 12; ++i) rows.push_back({rows.back()[0] + steps[i % 4], rows.back()[1] + steps[(i + 1) % 4]});
  const Motion mo = test::synthetic(rows, {1, 2});
  Params p;
  p.bits = 4;  // 16 buckets, 4 distinct keys
  p.rqt = 4;
  const MotionMatrix X = test::decode_X(encode(mo, p), rows.size(), 2);
  CHECK((X.array() == mo.X.array()).all());
}

namespace {
// Checks the documented bucketing rules on one segment of a real clip and returns the bucket sizes.
std::vector<std::uint32_t> check_buckets(const Motion& mo, std::size_t row0, std::size_t rows, std::size_t fdf, int bits) {
  Params p;
  p.bits = bits;
  const impl::Prepared pr = impl::prepare(mo, p);
  const std::size_t m = pr.m;
  std::vector<impl::Entry> sorted;
  impl::sorted_entries(pr.key.data(), row0, rows, m, sorted);
  std::vector<float> table(std::size_t{1} << bits);
  std::vector<std::uint16_t> idx(rows * m, 0xffff);
  std::vector<std::uint32_t> count(table.size());
  impl::SegmentInput in{sorted, fdf, bits, TableMode::selective, pr.d.data() + row0 * m, pr.level.data(),
                        pr.weight.data()};
  const int used = impl::build_table(in, table.data(), idx.data(), count.data());
  // Equal keys share one bucket; buckets are increasing in key; sizes add up.
  std::map<std::int64_t, std::uint16_t> bucket_of;
  std::int64_t last_key = std::numeric_limits<std::int64_t>::min();
  std::uint16_t last_bucket = 0;
  std::vector<std::uint32_t> seen(table.size(), 0);
  for (const auto& e : sorted) {
    if (e.col < fdf) continue;
    const std::uint16_t b = idx[e.pos];
    REQUIRE(b < table.size());
    auto [it, fresh] = bucket_of.emplace(e.key, b);
    REQUIRE(it->second == b);
    if (e.key != last_key) REQUIRE(b >= last_bucket);
    last_key = e.key;
    last_bucket = b;
    ++seen[b];
  }
  REQUIRE(seen == count);
  const std::size_t N = rows * (m - fdf);
  const std::size_t K = table.size();
  REQUIRE(std::accumulate(count.begin(), count.end(), std::size_t{0}) == N);
  // Every bucket is used when there are at least 2^b distinct keys, and the table is non-decreasing.
  REQUIRE(static_cast<std::size_t>(used) == std::min(K, bucket_of.size()));
  for (std::size_t j = 1; j < K; ++j) REQUIRE(table[j] >= table[j - 1]);
  return count;
}
}  // namespace

TEST_CASE("equal-frequency buckets on real clips: each holds about N/2^b", "[bapindex][bucket]") {
  for (const char* name : {"02_03", "05_02"}) {
    const Motion& mo = test::clip(name);
    const std::size_t rows = std::min<std::size_t>(std::size_t(mo.frames()) - 1, 300);
    for (int bits : {3, 6, 8})
      for (std::size_t fdf : {0, 6}) {
        INFO(name << " b=" << bits << " FDF=" << fdf);
        const auto count = check_buckets(mo, 0, rows, fdf, bits);
        const double N = double(rows * (std::size_t(mo.dofs()) - fdf)), K = double(count.size());
        // Sizes differ from N/2^b by no more than the rounding to whole keys allows: with real data
        // the bulk of the buckets sits within a factor 2 of N/2^b, and none is empty.
        std::size_t near = 0;
        for (auto c : count) {
          REQUIRE(c > 0);
          near += c >= N / K / 2 && c <= 2 * N / K;
        }
        CHECK(double(near) >= 0.8 * K);
      }
  }
}

namespace bap {
CodecEntry bapindex_codec_entry();  // codecs/bapindex/entry.cpp, listed by codecs/registry.cpp
}

TEST_CASE("the registry entry creates bapindex from the CLI keys and rejects bad ones", "[bapindex][codec]") {
  // test_bapindex links bap_bapindex only (tests/CMakeLists.txt), so the entry is taken directly.
  const CodecEntry entry = bapindex_codec_entry();
  CHECK(entry.name == "bapindex");
  CHECK(entry.extension == ".bai");
  CHECK(entry.magic == 0x31494142u);
  auto codec = entry.create({{"fdf", "6"}, {"bits", "7"}, {"nd", "40"}, {"lut", "weighted"}, {"alpha", "2"},
                             {"rqt", "5000"}, {"closed-loop", "1"}, {"unwrap", "1"}, {"pack", "1"}});
  CHECK(codec->describe() == "FDF=6 b=7 nd=40 lut=weighted alpha=2 rqt=5000 packed closed-loop unwrap");
  const Motion& mo = test::clip("16_01");
  const Encoded e = codec->encode(mo);
  const StreamInfo info = codec->stream_info(e.bytes, "x.bai");
  CHECK(info.frames == mo.frames());
  CHECK(info.dofs == mo.dofs());
  CHECK(info.fps == mo.fps);
  CHECK(info.skeleton_hash == mo.skeleton.layout_hash());
  std::uint32_t magic;
  std::memcpy(&magic, e.bytes.data(), 4);
  CHECK(magic == entry.magic);
  CHECK(codec->decode_working_bytes(e.bytes) == 4u << 7);
  MotionMatrix back(mo.frames(), mo.dofs());
  codec->decode(e.bytes, back, "x.bai");
  CHECK(back.rows() == mo.frames());
  CHECK(entry.create({})->describe() == "FDF=0 b=8 nd=n-1 lut=selective");

  CHECK_THROWS_AS(entry.create({{"bogus", "1"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"bits", "0"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"bits", "17"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"nd", "0"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"nd", "-3"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"fdf", "-1"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"fdf", "six"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"lut", "median"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"alpha", "2"}}), UsageError);  // alpha without --lut weighted
  CHECK_THROWS_AS(entry.create({{"rqt", "0"}}), UsageError);
  CHECK_THROWS_AS(entry.create({{"pack", "maybe"}}), UsageError);
  // FDF > m is known only once the motion is: encode refuses it.
  auto wide = entry.create({{"fdf", "63"}});
  CHECK_THROWS_AS(wide->encode(mo), UsageError);
}

TEST_CASE("encode refuses impossible QCPs and unusable motions", "[bapindex][codec]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.fdf = 63;
  CHECK_THROWS_AS(encode(mo, p), UsageError);
  p = Params{};
  p.bits = 0;
  CHECK_THROWS_AS(encode(mo, p), UsageError);
  p.bits = 17;
  CHECK_THROWS_AS(encode(mo, p), UsageError);
  p = Params{};
  p.nd = -1;
  CHECK_THROWS_AS(encode(mo, p), UsageError);
  Motion bad = mo;
  bad.X(5, 7) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(encode(bad, Params{}), InputError);
  Motion no_levels = mo;
  no_levels.columns.clear();
  CHECK_THROWS_AS(encode(no_levels, Params{}), UsageError);
  Motion empty = mo;
  empty.X.resize(0, mo.dofs());
  CHECK_THROWS_AS(encode(empty, Params{}), UsageError);
}

TEST_CASE("a one-frame motion is I alone", "[bapindex][codec]") {
  const Motion one = test::synthetic({{1.5f, -2.0f, 3.25f}}, {1, 2, 3});
  const Encoded e = encode(one, Params{});
  CHECK(e.bytes.size() == kFileOverheadBytes + 4 * 3);
  const MotionMatrix X = test::decode_X(e, 1, 3);
  CHECK((X.array() == one.X.array()).all());
}

TEST_CASE("unwrap option: --unwrap turns a ±180° jump into a small step", "[bapindex][unwrap]") {
  // A rotation turning steadily by 3° a frame through 180°: the raw difference jumps by −357°.
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 60; ++i) {
    float a = 150.0f + 3.0f * float(i);
    if (a > 180.0f) a -= 360.0f;
    rows.push_back({a, 0.5f * float(i)});
  }
  const Motion mo = test::synthetic(rows, {1, 1}, {DofKind::rx, DofKind::tx});
  Params p;
  p.bits = 1;  // two buckets: without unwrapping, the −357° jump shares one with the 0.5 steps
  auto max_angle_error = [&](const MotionMatrix& X) {
    double e = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const double d = std::remainder(double(X(i, 0)) - double(mo.X(i, 0)), 360.0);  // modulo 360°
      e = std::max(e, std::abs(d));
    }
    return e;
  };
  const double open = max_angle_error(test::decode_X(encode(mo, p), rows.size(), 2));
  p.unwrap = true;
  const double unwrapped = max_angle_error(test::decode_X(encode(mo, p), rows.size(), 2));
  CHECK(unwrapped < 1e-3);  // every step is 3°: one bucket reproduces it
  CHECK(open > 5);          // the jump lands in a bucket averaged with small steps
}

TEST_CASE("the registry entry documents every option parse_options accepts, and its frontier grids", "[bapindex][codec]") {
  const CodecEntry e = bapindex_codec_entry();
  for (const auto& o : e.options) {
    INFO(o.name);
    const std::string v = o.kind == OptionKind::flag ? "1" : o.default_value == "n-1" ? "40" : o.default_value;
    CodecOptions opt{{o.name, v}};
    if (o.name == "alpha") opt["lut"] = "weighted";
    CHECK_NOTHROW(parse_options(opt));
  }
  CHECK_THROWS_AS(parse_options({{"no-such-option", "1"}}), UsageError);
  const auto full = e.frontier_grid(false), reduced = e.frontier_grid(true);
  CHECK(full.size() == 2 * 6 * 2 * 3);
  REQUIRE(reduced.size() == 3);
  for (const auto& o : reduced) {
    const Params p = parse_options(o);
    CHECK(p.closed_loop);
    CHECK(p.pack);
    CHECK(p.fdf == 0);
    CHECK((p.bits == 4 || p.bits == 6 || p.bits == 8));
  }
  std::set<std::string> distinct;
  for (const auto& o : full) distinct.insert(parse_options(o).describe());
  CHECK(distinct.size() == full.size());
}
