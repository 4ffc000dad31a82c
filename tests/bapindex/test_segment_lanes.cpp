// The QCP search's AVX-512 bucketing (SegmentLists::build_lanes, eight FDFs per pass) against
// its scalar pass (build(), one FDF per pass; itself checked against encode → decode by
// test_search_fast.cpp): the same tables and indices bit for bit, and the same grid.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/prepare.h"
#include "codecs/bapindex/impl/segment_lists.h"
#include "codecs/bapindex/qcp_search.h"
#include "base/error.h"
#include "codecs/motion/resample.h"

using namespace bap;
using namespace bap::bapindex;

namespace {

using impl::SegmentLists;

struct Sorted {
  impl::Prepared pr;
  std::vector<impl::Entry> entries;
  std::vector<std::uint32_t> row_of, level_rank;
};

// What qcp_search hands SegmentLists::split (the same steps, written here).
Sorted sorted_clip(const Motion& mo, const Params& p) {
  Sorted s;
  s.pr = impl::prepare(mo, p);
  const std::size_t m = std::size_t(mo.dofs()), rows = std::size_t(mo.frames()) - 1;
  impl::sorted_entries(s.pr.key.data(), 0, rows, m, s.entries);
  for (const impl::Entry& e : s.entries) s.row_of.push_back(e.pos / std::uint32_t(m));
  std::vector<int> levels(s.pr.level);
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  for (int l : s.pr.level)
    s.level_rank.push_back(std::uint32_t(std::lower_bound(levels.begin(), levels.end(), l) - levels.begin()));
  return s;
}

// Every FDF 0..m at one nd and b: build() per FDF against build_lanes() per eight; counts the
// segments compared.
std::size_t compare_lanes(const Motion& mo, const Params& p, std::size_t nd) {
  const Sorted s = sorted_clip(mo, p);
  const std::size_t m = std::size_t(mo.dofs()), rows = std::size_t(mo.frames()) - 1, K = std::size_t{1} << p.bits;
  const SegmentLists::Table t{p.bits, p.lut, s.pr.weight.data()};
  SegmentLists scalar, lanes;
  scalar.split(s.entries, s.row_of.data(), s.pr.d.data(), s.level_rank.data(), rows, m, nd);
  lanes.split(s.entries, s.row_of.data(), s.pr.d.data(), s.level_rank.data(), rows, m, nd);
  constexpr std::size_t L = SegmentLists::kLanes;
  std::vector<float> table(K), lane_tables(L * K);
  std::vector<std::uint16_t> idx(nd * m), lane_idx(nd * m * L);
  std::size_t compared = 0;
  for (std::size_t f0 = 0; f0 <= m; f0 += L) {
    const std::size_t count = std::min(L, m + 1 - f0);
    std::size_t fdf[L];
    for (std::size_t l = 0; l < count; ++l) fdf[l] = f0 + l;
    std::vector<std::vector<float>> lane_table(lanes.segments());
    std::vector<std::vector<std::uint16_t>> lane_index(lanes.segments());
    for (std::size_t k = 0; k < lanes.segments(); ++k) {
      std::fill(lane_idx.begin(), lane_idx.end(), 0xffff);
      lanes.build_lanes(k, fdf, count, t, lane_tables.data(), lane_idx.data());
      lane_table[k] = lane_tables;
      lane_index[k] = lane_idx;
    }
    lanes.advance(f0);
    for (std::size_t l = 0; l < count; ++l) {
      const std::size_t f = fdf[l], next = f < m ? f + 1 : f;
      scalar.drop_columns_below(f);
      for (std::size_t k = 0; k < scalar.segments(); ++k) {
        const std::size_t seg_rows = std::min(nd, rows - k * nd);
        scalar.build(k, next, t, table.data(), idx.data());
        INFO("nd " << nd << " b " << p.bits << " FDF " << f << " segment " << k);
        CHECK(std::memcmp(table.data(), lane_table[k].data() + l * K, K * sizeof(float)) == 0);
        std::size_t differ = 0;
        for (std::size_t r = 0; r < seg_rows; ++r)
          for (std::size_t c = f; c < m; ++c) differ += idx[r * m + c] != lane_index[k][(r * m + c) * L + l];
        CHECK(differ == 0);
        ++compared;
      }
      scalar.advance(next);
    }
  }
  return compared;
}

}  // namespace

TEST_CASE("the AVX-512 bucketing gives build()'s tables and indices bit for bit: every FDF, table mode, b",
          "[bapindex][search]") {
  if (!SegmentLists::lanes_supported()) {
    WARN("no AVX-512 F/BW/DQ/VL here: the lanes bucketing is not run");
    return;
  }
  for (const auto& name : test::default_clips()) {
    const Motion& mo = test::clip(name);
    const std::size_t rows = std::size_t(mo.frames()) - 1;
    INFO(name);
    for (std::size_t nd : {std::size_t(30), std::size_t(97), rows}) CHECK(compare_lanes(mo, Params{}, nd) > 0);
  }
  const Motion& jog = test::clip("02_03");
  Params p;
  for (TableMode lut : {TableMode::mean, TableMode::weighted, TableMode::selective})
    for (int bits : {1, 3, 6}) {
      p.lut = lut;
      p.bits = bits;
      INFO("table mode " << int(lut));
      CHECK(compare_lanes(jog, p, 40) > 0);
    }
}

TEST_CASE("the search's grid is the same bit for bit with either bucketing", "[bapindex][search]") {
  if (!SegmentLists::lanes_supported()) {
    WARN("no AVX-512 F/BW/DQ/VL here: only the scalar bucketing runs");
    SearchOptions o;
    o.bucket_path = DecoderPath::avx512;
    CHECK_THROWS_AS(qcp_search(test::clip("02_03"), o), UsageError);
    return;
  }
  const Motion mo = resample(test::clip("02_03"), 33.0);
  for (bool closed : {false, true}) {
    SearchOptions o;
    o.base.closed_loop = closed;
    o.nd_step = 7;
    o.bucket_path = DecoderPath::scalar;
    const SearchResult a = qcp_search(mo, o);
    o.bucket_path = DecoderPath::avx512;
    const SearchResult b = qcp_search(mo, o);
    REQUIRE(a.grid.size() == b.grid.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.grid.size(); ++i)
      differ += a.grid[i].fdf != b.grid[i].fdf || a.grid[i].nd != b.grid[i].nd || a.grid[i].def != b.grid[i].def ||
                a.grid[i].max_error != b.grid[i].max_error || a.grid[i].size_bytes != b.grid[i].size_bytes;
    INFO((closed ? "closed" : "open") << " loop, " << a.grid.size() << " points");
    CHECK(differ == 0);
    CHECK(a.grid.size() > 100);
  }
  SearchOptions o;
  o.bucket_path = DecoderPath::avx2;
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
}
