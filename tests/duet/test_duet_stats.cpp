// The duet's statistics on synthetic paired series, whose true ratio is known.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "reports/csv.h"
#include "reports/duet.h"
#include "reports/duet_stats.h"

using namespace bap::report;

namespace {
std::vector<double> series(double ratio, double sd, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sd);
  std::vector<double> d;
  for (int i = 0; i < n; ++i) d.push_back(std::log(ratio) + noise(rng));
  return d;
}
const double kFloor = std::log1p(0.03);
}  // namespace

TEST_CASE("duet stats: a known ratio is recovered within its interval, about 95 % of the time") {
  const PairedInterval one = paired_interval(series(1.2, 0.03, 30, 1));
  REQUIRE(one.ci_low);
  CHECK(*one.ci_low < 1.2);
  CHECK(*one.ci_high > 1.2);
  CHECK(one.ratio == Approx(1.2).epsilon(0.02));
  CHECK(duet_verdict(one, change_point(series(1.2, 0.03, 30, 1), kFloor / 2), kFloor).verdict == Verdict::slower);
  int covered = 0;
  for (unsigned seed = 0; seed < 400; ++seed) {
    const PairedInterval p = paired_interval(series(0.9, 0.05, 12, seed + 100));
    covered += *p.ci_low <= 0.9 && 0.9 <= *p.ci_high;
  }
  // 95 % nominal; 400 trials put 380 ± 9 (2 sd) inside when the interval is right.
  CHECK(covered >= 366);
  CHECK(covered <= 394);
  const auto faster = paired_interval(series(0.8, 0.03, 20, 7));
  CHECK(duet_verdict(faster, change_point(series(0.8, 0.03, 20, 7), kFloor / 2), kFloor).verdict == Verdict::faster);
}

TEST_CASE("duet stats: A/A series are `same`, and a shift inside the floor is `same` with a note") {
  for (unsigned seed = 0; seed < 100; ++seed) {
    const auto d = series(1.0, 0.03, 25, seed);
    const DuetVerdict v = duet_verdict(paired_interval(d), change_point(d, kFloor / 2), kFloor);
    INFO("seed " << seed);
    CHECK((v.verdict == Verdict::same || v.verdict == Verdict::unknown));
    CHECK(v.verdict != Verdict::faster);
    CHECK(v.verdict != Verdict::slower);
  }
  const auto small = series(1.015, 0.002, 25, 3);
  const DuetVerdict v = duet_verdict(paired_interval(small), change_point(small, kFloor / 2), kFloor);
  CHECK(v.verdict == Verdict::same);
  CHECK(v.note.find("excludes 1") != std::string::npos);
}

TEST_CASE("duet stats: a step in the middle of the series is `unknown`, naming where") {
  std::vector<double> d = series(1.0, 0.01, 15, 11);
  const auto later = series(1.15, 0.01, 15, 12);
  d.insert(d.end(), later.begin(), later.end());
  const ChangePoint cp = change_point(d, kFloor / 2);
  CHECK(cp.tested);
  CHECK(cp.found);
  CHECK(cp.at == 15);
  CHECK(cp.p_value < 0.01);
  const DuetVerdict v = duet_verdict(paired_interval(d), cp, kFloor);
  CHECK(v.verdict == Verdict::unknown);
  CHECK(v.note.find("before round 16") != std::string::npos);
  // A step smaller than the least step that counts is found significant but does not make the cell unknown.
  std::vector<double> tiny = series(1.0, 0.001, 15, 13);
  const auto tiny_later = series(1.004, 0.001, 15, 14);
  tiny.insert(tiny.end(), tiny_later.begin(), tiny_later.end());
  const ChangePoint small = change_point(tiny, kFloor / 2);
  CHECK(small.p_value < 0.01);
  CHECK_FALSE(small.found);
  // Stationary series: the test rarely fires (alpha 1 %).
  int fired = 0;
  for (unsigned seed = 0; seed < 200; ++seed) fired += change_point(series(1.0, 0.05, 30, 500 + seed), 0).found;
  CHECK(fired <= 8);
  // Too short to test.
  CHECK_FALSE(change_point(series(1.0, 0.05, 7, 1), 0).tested);
}

TEST_CASE("duet stats: the paired t p-value and the floor an A/A series sets") {
  CHECK(student_t_two_sided_p(1.0, 1) == Approx(0.5).margin(1e-9));    // Cauchy: P(|T| ≥ 1) = 1/2
  CHECK(student_t_two_sided_p(2.228, 10) == Approx(0.05).margin(2e-4));  // the t table's 97.5 % point
  CHECK(student_t_two_sided_p(0, 5) == Approx(1.0));
  CHECK(student_t_two_sided_p(63.657, 1) == Approx(0.01).margin(1e-4));
  PairedInterval aa;
  aa.rounds = 10;
  aa.ci_low = 0.95;
  aa.ci_high = 1.02;
  CHECK(noise_floor_of(aa, kFloor) == Approx(-std::log(0.95)));
  aa.ci_low = 0.99;
  CHECK(noise_floor_of(aa, kFloor) == Approx(kFloor));  // never below the stated floor
  const DuetVerdict two = duet_verdict(paired_interval(std::vector<double>{0.5, 0.5}), {}, kFloor);
  CHECK(two.verdict == Verdict::unknown);
  CHECK(two.note.find("too few rounds") != std::string::npos);
}

TEST_CASE("duet outcome: compare's CSV columns, method duet, and the A/A worker's floor") {
  DuetInput in;
  in.run_a = "A: x";
  in.run_b = "B: y";
  in.noise = true;
  DuetSeries s;
  s.key = "fps33/jog/bai8/decode_cpu_ns_per_frame";
  s.folder = "fps33";
  s.clip = s.motion = "jog";
  s.codec = "bai8";
  s.measure = "decode_cpu_ns_per_frame";
  s.unit = "ns";
  s.meter = "thread-cputime";
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.01);
  for (int i = 0; i < 20; ++i) {
    s.a.push_back(100 * std::exp(n(rng)));
    s.b.push_back(110 * std::exp(n(rng)));
    s.aa.push_back(100 * std::exp(n(rng) + 0.12));  // two processes of A 12 % apart: a floor above 12 %
  }
  in.series.push_back(s);
  s.codec = "mpeg4";
  s.aa.clear();
  in.series.push_back(s);
  const DuetOutcome o = duet_outcome(in);
  CHECK(o.comparison.table().header() == Comparison{}.table().header());
  CHECK(o.json.at("method") == "duet");
  REQUIRE(o.comparison.cells.size() == 2);
  const CompareCell& noisy = o.comparison.cells[0];
  REQUIRE(noisy.noise_factor);
  CHECK(*noisy.noise_factor > 1.12);
  CHECK(noisy.verdict == Verdict::same);  // 1.10 does not clear the A/A floor
  CHECK(o.comparison.cells[1].verdict == Verdict::slower);  // no A/A series: the stated 3 %
  CHECK(o.comparison.cells[1].note.find("default floor") != std::string::npos);
  CHECK(*o.comparison.cells[1].ratio == Approx(1.1).epsilon(0.01));
  CHECK(o.markdown.find("method: duet") != std::string::npos);
  CHECK(o.json.at("cells").at(0).at("rounds") == 20);
}
