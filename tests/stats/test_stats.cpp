// Statistics on samples with known answers, the warm-up and stopping rules on synthetic sequences,
// and the runner's interleaving and pinning (no timing assertions: timings are benchmarks).
#include <catch2/catch.hpp>
#include <sched.h>

#include <cmath>
#include <numeric>
#include <set>
#include <thread>

#include "bench/runner/runner.h"
#include "reports/stats.h"

using namespace bap;

TEST_CASE("summary statistics of a sample with known answers", "[stats]") {
  const std::vector<double> v = {9, 1, 8, 2, 7, 3, 100, 4, 6, 5};
  const stats::Summary s = stats::summarize(v);
  CHECK(s.n == 10);
  CHECK(s.min == 1);
  CHECK(s.max == 100);
  CHECK(s.median == 5.5);
  CHECK(s.mean == 14.5);
  // |x − 5.5| sorted: .5 .5 1.5 1.5 2.5 2.5 3.5 3.5 4.5 94.5
  CHECK(s.mad == 2.5);
  // Σ(x − 14.5)² = 8182.5 by hand; s = sqrt(8182.5 / 9)
  CHECK(s.stddev == Approx(30.15239).epsilon(1e-6));
  CHECK(s.cv == Approx(30.15239 / 14.5).epsilon(1e-6));
  // n = 10: the 95 % order-statistic interval is [x(2), x(9)] = [2, 9] (binomial tables)
  REQUIRE(s.median_ci95_half);
  CHECK(*s.median_ci95_low == 2);
  CHECK(*s.median_ci95_high == 9);
  CHECK(*s.median_ci95_half == 3.5);
}

TEST_CASE("the median's 95 % interval ranks match binomial tables", "[stats]") {
  CHECK(stats::median_ci95_rank(5) == 0);   // 2·(1/2)^5 = 6.25 % > 5 %: no 95 % interval
  CHECK(stats::median_ci95_rank(6) == 1);   // 2/64 = 3.1 %
  CHECK(stats::median_ci95_rank(10) == 2);
  CHECK(stats::median_ci95_rank(20) == 6);  // [x(6), x(15)]
  CHECK(stats::median_ci95_rank(100) == 40);  // [x(40), x(61)]
  const std::vector<double> five = {1, 2, 3, 4, 5};
  CHECK_FALSE(stats::summarize(five).median_ci95_half);
  CHECK(stats::summarize(std::vector<double>{}).n == 0);
  const std::vector<double> odd = {3, 1, 2};
  CHECK(stats::summarize(odd).median == 2);
  CHECK(stats::summarize(odd).stddev == 1);
}

TEST_CASE("warm-up rule: stable once the last window's median stops moving", "[stats]") {
  // A cold start that settles: 200, 150, 120, then 100 ± 1.
  std::vector<double> v = {200, 150, 120, 100, 101, 99};
  CHECK_FALSE(stats::warm(v, 3, 0.02));  // medians 150 → 100
  v.insert(v.end(), {100, 101, 99});
  CHECK(stats::warm(v, 3, 0.02));        // 100 → 100
  CHECK_FALSE(stats::warm(std::vector<double>{100, 100, 100}, 3, 0.02));  // fewer than 2k samples
}

TEST_CASE("stopping rule: a tight sequence stops on the CI, a noisy one at the time cap", "[stats]") {
  bench::RunnerOptions o;
  o.min_reps = 5;
  o.min_seconds = 0.0;
  o.max_seconds = 0.995;
  o.target_ci = 0.01;
  // 100 ± 0.5 %: converges as soon as an interval exists (n = 6).
  std::vector<double> tight;
  std::string stop;
  for (int i = 0; stop.empty() && i < 1000; ++i) {
    tight.push_back(100 + (i % 2 ? 0.5 : -0.5));
    stop = bench::stop_rule(tight, 0.001 * (i + 1), o);
  }
  CHECK(stop == "ci");
  CHECK(tight.size() == 6);
  // Two levels 20 % apart, alternating: the median's interval spans both, so it never converges.
  std::vector<double> noisy;
  stop.clear();
  int i = 0;
  for (; stop.empty() && i < 10000; ++i) {
    noisy.push_back(i % 2 ? 100 : 120);
    stop = bench::stop_rule(noisy, 0.01 * (i + 1), o);
  }
  CHECK(stop == "time cap");
  CHECK(i == 100);  // 100 × 0.01 s passes the 0.995 s cap
  // A minimum time holds a converged sequence back.
  o.min_seconds = 0.5;
  CHECK(bench::stop_rule(tight, 0.1, o).empty());
  CHECK(bench::stop_rule(tight, 0.5, o) == "ci");
  // And the repetition cap ends anything.
  o.max_reps = 3;
  o.min_reps = 2;
  CHECK(bench::stop_rule(std::vector<double>{1, 2, 3}, 0.0, o) == "rep cap");
}

TEST_CASE("the runner interleaves the operations' repetitions and pins the thread", "[stats][runner]") {
  bench::RunnerOptions o;
  o.counters = false;
  o.rapl = false;
  o.rep_seconds = 1e-12;  // one call per repetition
  o.warmup_min = 2;
  o.warmup_max_reps = 2;
  o.min_reps = 6;
  o.min_seconds = 0;
  o.max_seconds = 0;  // stop at min_reps
  bench::Runner runner(o);
  std::vector<int> order, cpus;
  volatile double sink = 0;
  auto work = [&](int id) {
    order.push_back(id);
    cpus.push_back(::sched_getcpu());
    for (int k = 0; k < 2000; ++k) sink = sink + std::sqrt(static_cast<double>(k));
  };
  bench::GroupMeasurement g = runner.run_interleaved(
      {{"A", [&] { work(0); }, 10, 100}, {"B", [&] { work(1); }, 20, 200}, {"C", [&] { work(2); }, 5, 50}});
  REQUIRE(g.ops.size() == 3);
  // calibration: a cold call, then one batch of 1 timed twice (it already lasts rep_seconds / 8), op by
  // op: A A A B B B C C C; then warm-up (2) and timed (6) calls each, strictly interleaved A B C A B C ...
  REQUIRE(order.size() == 33);
  for (std::size_t k = 0; k < 9; ++k) CHECK(order[k] == static_cast<int>(k / 3));
  for (std::size_t k = 9; k < order.size(); ++k) CHECK(order[k] == static_cast<int>(k % 3));
  for (const auto& op : g.ops) {
    CHECK(op.reps == 6);
    CHECK(op.cpu.values.size() == 6);
    CHECK(op.wall.values.size() == 6);
    CHECK((op.stop == "time cap" || op.stop == "ci"));  // both stop at min_reps here
    CHECK(op.calls_per_rep == 1);
    CHECK((op.cpu.meter == "thread-cputime"));  // counters off: the clock_gettime fallback
  }
  if (g.cpu >= 0) {
    CHECK(g.pinning == "pinned to CPU " + std::to_string(g.cpu));
    // every timed call ran on the pinned CPU
    for (std::size_t k = 15; k < cpus.size(); ++k) CHECK(cpus[k] == g.cpu);
  } else {
    CHECK(g.pinning.rfind("not pinned", 0) == 0);
  }
  CHECK(g.load_before >= 0);
  // Normalised per frame: B handles twice A's frames for the same work.
  CHECK(g.ops[1].frames_per_call == 20);
  CHECK_FALSE(g.ops[0].cycles_per_frame().value);  // never a made-up cycle count
  CHECK(g.ops[0].cost_per_frame().unit == "ns");
}

TEST_CASE("busy-machine rule", "[stats]") {
  CHECK_FALSE(bench::machine_busy(1.0, 2));   // the benchmark's own thread
  CHECK_FALSE(bench::machine_busy(2.0, 2));   // one more runnable thread on 2 CPUs: 0.5 per CPU
  CHECK(bench::machine_busy(2.5, 2));
  CHECK_FALSE(bench::machine_busy(-1, 2));    // unreadable
}

#include "reports/tables.h"

TEST_CASE("table2 and table3 never repeat a column name", "[stats][tables]") {
  report::ClipStudy c;
  c.motion = "m";
  c.clip = "c";
  // Two rows as the study gives them: the budget row with its encode timed, and a searched row whose
  // settings name columns of their own.
  report::StudyStream budget, searched;
  budget.label = "m4";
  budget.table1 = budget.table2 = budget.budget = true;
  budget.encode_timing = "bai";
  budget.encode.wall_ms = {1, 2, 3};
  budget.encode.median_ms = 2;
  budget.encode.reps = 3;
  searched.label = "b-8";
  searched.table2 = searched.fits_budget = true;
  searched.search_timing = "qcp_search";
  searched.settings = {{"fdf", TableCell::integer(3)}, {"nd", TableCell::integer(4)}};
  c.streams = {budget, searched};
  c.table3_cells = {{"qcp_search_grid_points", TableCell::integer(7)}};
  for (const report::CsvTable& t : {report::build_table2({c}), report::build_table3({c}), report::build_samples({c})}) {
    std::set<std::string> seen;
    for (const auto& h : t.header()) {
      INFO(h);
      CHECK(seen.insert(h).second);
    }
  }
  const report::CsvTable t3 = report::build_table3({c});
  CHECK(t3.at(0, "bai_encode_ms_n") == "3");
  CHECK(t3.at(0, "bai_encode_ms_mad") == "1");
  CHECK(t3.at(0, "bai_encode_ms_median") == "2");
  CHECK(t3.at(0, "qcp_search_grid_points") == "7");
  const report::CsvTable t2 = report::build_table2({c});
  CHECK(t2.at(0, "b_8_fdf") == "3");  // the label's '-' is '_' in the column prefix
  CHECK(t2.at(0, "b_8_settings") == "fdf=3 nd=4");
  CHECK(t2.at(0, "budget_row") == "m4");
}

TEST_CASE("calibration ignores a slow first call: repetitions get the calls a warm operation needs", "[stats][runner]") {
  bench::RunnerOptions o;
  o.counters = false;
  o.rapl = false;
  o.rep_seconds = 0.0005;
  o.warmup_max_reps = 2;
  o.min_reps = 3;
  o.min_seconds = 0;
  o.max_seconds = 0;
  bench::Runner runner(o);
  bool first = true;
  volatile double sink = 0;
  // Cold: 20 ms (a page-faulting first decode); warm: about a microsecond of arithmetic.
  auto op = [&] {
    if (first) std::this_thread::sleep_for(std::chrono::milliseconds(20)), first = false;
    for (int k = 0; k < 200; ++k) sink = sink + std::sqrt(static_cast<double>(k));
  };
  const bench::OpMeasurement m = runner.run("cold-first", op, 1, 1);
  // One cold call alone would give ceil(0.5 ms / 20 ms) = 1 call per repetition, and every sample
  // would carry the meters' start/stop cost; warm calls of ≤ 10 µs give at least 50.
  CHECK(m.calls_per_rep >= 50);
}

namespace {
// Meters off, 2 warm-up samples, stop at min_reps: runner tests that look at calibration and pooling.
bench::RunnerOptions quick_runner_options(double rep_seconds, int min_reps) {
  bench::RunnerOptions o;
  o.counters = false;
  o.rapl = false;
  o.rep_seconds = rep_seconds;
  o.warmup_max_reps = 2;
  o.min_reps = min_reps;
  o.min_seconds = 0;
  o.max_seconds = 0;
  return o;
}
}  // namespace

TEST_CASE("calibration counts CPU time: a call held up off the CPU does not cut the calls per repetition", "[stats][runner]") {
  bench::Runner runner(quick_runner_options(0.0005, 3));
  int calls = 0;
  volatile double sink = 0;
  // The second call (the first of calibration's batches) waits 20 ms off the CPU, as a preempted one
  // does on a loaded machine; every call is otherwise about a microsecond of arithmetic.
  auto op = [&] {
    if (++calls == 2) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (int k = 0; k < 200; ++k) sink = sink + std::sqrt(static_cast<double>(k));
  };
  const bench::OpMeasurement m = runner.run("held-up", op, 1, 1);
  // Timed by the wall clock that batch would give ceil(0.5 ms / 20 ms) = 1 call per repetition.
  CHECK(m.calls_per_rep >= 50);
}

TEST_CASE("rounds pool into one measurement: samples appended and labelled, repetitions summed", "[stats][runner]") {
  bench::Runner runner(quick_runner_options(1e-12, 6));
  volatile double sink = 0;
  auto op = [&] {
    for (int k = 0; k < 200; ++k) sink = sink + std::sqrt(static_cast<double>(k));
  };
  bench::RoundOptions round;
  round.min_reps = 4;
  bench::OpMeasurement a = runner.run_interleaved({{"op", op, 2, 2}}, round).ops.front();
  round.min_reps = 6;
  bench::OpMeasurement b = runner.run_interleaved({{"op", op, 2, 2}}, round).ops.front();
  REQUIRE(a.reps == 4);
  REQUIRE(b.reps == 6);
  const std::vector<double> wall_a = a.wall.values, wall_b = b.wall.values;
  bench::append_round(a, std::move(b));
  CHECK(a.reps == 10);
  CHECK(a.rounds == std::vector<int>{1, 1, 1, 1, 2, 2, 2, 2, 2, 2});
  REQUIRE(a.wall.values.size() == 10);
  CHECK(std::equal(wall_a.begin(), wall_a.end(), a.wall.values.begin()));
  CHECK(std::equal(wall_b.begin(), wall_b.end(), a.wall.values.begin() + 4));
  CHECK(a.cpu.values.size() == 10);
}
