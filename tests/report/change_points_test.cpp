// E-divisive means (reports/change_points): the statistic against hand-computed values, then the
// hierarchical search with its permutation test on series whose changes are known.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "reports/change_points.h"

using bap::report::ChangePointOptions;
using bap::report::e_divisive;
using bap::report::e_divisive_statistic;
using bap::report::energy_divergence;

namespace {

// A commit's samples: `n` values spread ±3 % around `centre` in a fixed, irregular pattern (no RNG:
// the expected answers must not depend on the code under test's generator).
std::vector<double> commit(double centre, int n = 8, int phase = 0) {
  static const double pattern[] = {0.013, -0.021, 0.004, 0.029, -0.008, -0.027, 0.017, -0.002, 0.024, -0.015, 0.009};
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(centre * (1 + pattern[(i + phase) % 11]));
  return v;
}

}  // namespace

TEST_CASE("E-divisive statistic equals the hand-computed energy distance", "[change_points]") {
  // X = {0, 0}, Y = {1, 1}: every cross distance 1, within 0: ê = 2·4/4 = 2, q̂ = 2·2/4 · 2 = 2.
  const std::vector<double> x = {0, 0}, y = {1, 1};
  CHECK(energy_divergence(x, y) == Approx(2.0));
  CHECK(e_divisive_statistic(x, y) == Approx(2.0));
  // X = {0, 2}, Y = {1}: cross |0−1| + |2−1| = 2, so 2·2/2 = 2; within X |0−2| = 2 over one pair: ê = 0.
  const std::vector<double> a = {0, 2}, b = {1};
  CHECK(energy_divergence(a, b) == Approx(0.0).margin(1e-12));
  // X = {0, 1, 2}, Y = {4, 6}: cross (4+6+3+5+2+4)/6 = 4, ·2 = 8; within X (1+2+1)/3 = 4/3; within Y 2.
  // ê = 8 − 4/3 − 2 = 14/3; q̂ = 6/5 · 14/3 = 5.6. With alpha = 2, squares: cross (16+36+9+25+4+16)/6 = 53/3,
  // ·2 = 106/3; within X (1+4+1)/3 = 2; within Y 4: ê = 106/3 − 6 = 88/3.
  const std::vector<double> p = {0, 1, 2}, q = {4, 6};
  CHECK(e_divisive_statistic(p, q) == Approx(5.6));
  CHECK(energy_divergence(p, q, 1.5) > 0);
  CHECK(energy_divergence(p, q, 1.999) == Approx(88.0 / 3).epsilon(0.01));
  // The same distribution on both sides: the within terms (no self-pairs) outweigh the cross term.
  CHECK(energy_divergence(std::vector<double>{1, 2}, std::vector<double>{1, 2}) < 0);
}

TEST_CASE("E-divisive finds one injected step at its commit and nowhere else", "[change_points]") {
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 5; ++c) groups.push_back(commit(c < 3 ? 100.0 : 150.0, 8, c));
  const auto cps = e_divisive(groups);
  REQUIRE(cps.size() == 1);
  CHECK(cps[0].group == 3);
  CHECK(cps[0].p_value <= 0.05);
  CHECK_FALSE(cps[0].below_floor);
  // The medians of commits 0–2 and 3–4, read off the pattern: 100 · (1 + 0.004) and 150 · (1 + 0.004)
  // are not exact medians of 24 and 16 samples, so bound them by the pattern's spread.
  CHECK(cps[0].median_before == Approx(100).epsilon(0.03));
  CHECK(cps[0].median_after == Approx(150).epsilon(0.03));
  CHECK(cps[0].ratio == Approx(1.5).epsilon(0.05));
}

TEST_CASE("E-divisive finds two steps, each at its commit", "[change_points]") {
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 10; ++c) groups.push_back(commit(c < 3 ? 100.0 : c < 7 ? 70.0 : 120.0, 8, c));
  const auto cps = e_divisive(groups);
  REQUIRE(cps.size() == 2);
  CHECK(cps[0].group == 3);
  CHECK(cps[1].group == 7);
  CHECK(cps[0].ratio < 1);  // a speed-up
  CHECK(cps[1].ratio > 1);
}

TEST_CASE("E-divisive reports no change in noise of one level, nor in a constant series", "[change_points]") {
  std::vector<std::vector<double>> noise, flat;
  for (int c = 0; c < 8; ++c) {
    noise.push_back(commit(100.0, 8, 3 * c));
    flat.push_back(std::vector<double>(5, 42.0));
  }
  CHECK(e_divisive(noise).empty());
  CHECK(e_divisive(flat).empty());
}

TEST_CASE("E-divisive: a significant shift below the floor is reported apart", "[change_points]") {
  // A 2 % step in samples that do not overlap: significant, but under the 5 % floor.
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 6; ++c) {
    std::vector<double> g;
    for (int i = 0; i < 8; ++i) g.push_back((c < 3 ? 100.0 : 102.0) + 0.01 * i);
    groups.push_back(g);
  }
  const auto cps = e_divisive(groups);
  REQUIRE(cps.size() == 1);
  CHECK(cps[0].group == 3);
  CHECK(cps[0].below_floor);
  ChangePointOptions o;
  o.min_magnitude = 0.01;
  const auto strict = e_divisive(groups, o);
  REQUIRE(strict.size() == 1);
  CHECK_FALSE(strict[0].below_floor);
}

TEST_CASE("E-divisive: too few permutations cannot reach significance", "[change_points]") {
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 5; ++c) groups.push_back(commit(c < 3 ? 100.0 : 150.0, 8, c));
  ChangePointOptions o;
  o.permutations = 9;  // smallest p = 1/10 > 0.05
  CHECK(e_divisive(groups, o).empty());
}

TEST_CASE("E-divisive: one value per commit, a long series", "[change_points]") {
  // One sample per commit, as a callgrind count or a median is: 12 commits, a step at 6.
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 12; ++c) groups.push_back({(c < 6 ? 200.0 : 260.0) * (1 + 0.01 * ((c * 7) % 5 - 2))});
  const auto cps = e_divisive(groups);
  REQUIRE(cps.size() == 1);
  CHECK(cps[0].group == 6);
}

TEST_CASE("E-divisive is deterministic, and thinning keeps the answer", "[change_points]") {
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 5; ++c) groups.push_back(commit(c < 2 ? 10.0 : 13.0, 40, c));
  const auto a = e_divisive(groups), b = e_divisive(groups);
  REQUIRE(a.size() == 1);
  REQUIRE(b.size() == 1);
  CHECK(a[0].p_value == b[0].p_value);
  CHECK(a[0].group == 2);
  ChangePointOptions all;
  all.max_samples_per_group = 0;
  all.max_samples_total = 0;
  const auto c = e_divisive(groups, all);
  REQUIRE(c.size() == 1);
  CHECK(c[0].group == 2);
}

TEST_CASE("E-divisive rejects what it cannot judge", "[change_points]") {
  CHECK(e_divisive({}).empty());
  CHECK(e_divisive({{1.0, 2.0}}).empty());
  CHECK_THROWS_AS(e_divisive({{1.0}, {}}), std::invalid_argument);
  CHECK_THROWS_AS(e_divisive({{1.0}, {NAN}}), std::invalid_argument);
  ChangePointOptions o;
  o.alpha = 2;
  CHECK_THROWS_AS(e_divisive({{1.0}, {2.0}}, o), std::invalid_argument);
}

TEST_CASE("E-divisive on a log scale: a step under one huge outlier per commit", "[change_points]") {
  // A busy VM's wall times: each commit has one repetition ~9× the rest. Step ×1.5 from commit 2 on.
  std::vector<std::vector<double>> groups;
  for (int c = 0; c < 5; ++c) {
    std::vector<double> g = commit(c < 2 ? 100.0 : 150.0, 12, c);
    g.push_back((c < 2 ? 100.0 : 150.0) * (9 + 0.7 * c));
    groups.push_back(g);
  }
  ChangePointOptions o;
  o.log_scale = true;
  const auto cps = e_divisive(groups, o);
  REQUIRE(cps.size() == 1);
  CHECK(cps[0].group == 2);
  CHECK(cps[0].ratio == Approx(1.5).epsilon(0.05));  // from the values, not their logs
  CHECK_THROWS_AS(e_divisive({{1.0}, {0.0}}, o), std::invalid_argument);
}
