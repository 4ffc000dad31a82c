// compare: the U test, the Hodges–Lehmann ratio and its interval, verdicts on synthetic samples with known
// answers, and run folders (TSC rates, intersections, old formats) written here.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "reports/compare.h"
#include "reports/compare_stats.h"
#include "shell_command.h"
#include "test_data.h"

using namespace bap;
using namespace bap::report;
namespace fs = std::filesystem;

namespace {

// splitmix64 and Box–Muller: the same numbers on every platform and standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  double uniform() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) / 9007199254740992.0;
  }
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t s_;
};

// n costs around `median` with multiplicative noise of relative spread `sigma`.
std::vector<double> costs(Rng& rng, std::size_t n, double median, double sigma) {
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back(median * std::exp(sigma * rng.normal()));
  return v;
}

// The exact null distribution of U by enumerating every way to split ranks 1..m+n into A and B.
std::vector<double> brute_force_counts(int m, int n) {
  std::vector<double> counts(static_cast<std::size_t>(m * n + 1), 0.0);
  for (std::uint32_t mask = 0; mask < (1u << (m + n)); ++mask) {
    if (__builtin_popcount(mask) != n) continue;  // bits set: ranks in B
    int u = 0, a_below = 0;
    for (int r = 0; r < m + n; ++r) {
      if (mask & (1u << r)) u += a_below;  // B's value at rank r exceeds every A below it
      else ++a_below;
    }
    counts[static_cast<std::size_t>(u)] += 1;
  }
  return counts;
}

struct FakeCell {
  std::string clip, codec, measure, unit, meter;
  std::vector<double> values;
  std::vector<int> rounds = {};  // per value; empty: the file has no round column (a run before rounds)
  std::map<std::string, double> state = {};  // machine-state column -> its value on every row; empty: none
};

// A `tables` folder as compare reads it: machine.json and <folder>/samples.csv.
void write_run(const fs::path& dir, const std::string& commit, std::optional<double> tsc_hz,
               const std::vector<std::string>& clips, const std::map<std::string, std::vector<FakeCell>>& folders,
               const std::string& cpu = "Test CPU") {
  fs::create_directories(dir);
  nlohmann::json j;
  j["machine"] = {{"cpu", {{"model_name", cpu}}}};
  j["git_commit"] = commit;
  if (tsc_hz) j["tsc_hz"] = *tsc_hz;
  j["data"] = nlohmann::json::array();
  for (const auto& c : clips) j["data"].push_back({{"clip", c}, {"xxh64", "hash-of-" + c}, {"asf_xxh64", "asf"}});
  j["folders"] = nlohmann::json::array();
  for (const auto& [name, cells] : folders) {
    j["folders"].push_back(name);
    fs::create_directories(dir / name);
    std::ofstream s(dir / name / "samples.csv");
    const bool rounds = std::any_of(cells.begin(), cells.end(), [](const FakeCell& c) { return !c.rounds.empty(); });
    std::vector<std::string> state_columns;  // as samples.csv since the machine's state is recorded
    for (const auto& c : cells)
      for (const auto& [col, v] : c.state)
        if (std::find(state_columns.begin(), state_columns.end(), col) == state_columns.end()) state_columns.push_back(col);
    s << (rounds ? "clip,codec,measure,unit,meter,rep,round,value" : "clip,codec,measure,unit,meter,rep,value");
    for (const auto& col : state_columns) s << "," << col;
    s << "\n";
    for (const auto& c : cells)
      for (std::size_t i = 0; i < c.values.size(); ++i) {
        s << c.clip << "," << c.codec << "," << c.measure << "," << c.unit << "," << c.meter << "," << i << ",";
        if (rounds) s << (i < c.rounds.size() ? c.rounds[i] : 1) << ",";
        s << fmt::format("{:.17g}", c.values[i]);
        for (const auto& col : state_columns) {
          auto it = c.state.find(col);
          s << "," << (it == c.state.end() ? std::string() : fmt::format("{:g}", it->second));
        }
        s << "\n";
      }
  }
  std::ofstream(dir / "machine.json") << j.dump(2);
}

FakeCell cpu_cell(const std::string& clip, const std::string& codec, std::vector<double> v) {
  return {clip, codec, "decode_cpu_ns_per_frame", "ns", "thread-cputime", std::move(v)};
}

const CompareCell& cell_of(const Comparison& c, const std::string& clip, const std::string& codec,
                           const std::string& measure) {
  for (const auto& x : c.cells)
    if (x.clip == clip && x.codec == codec && x.measure == measure) return x;
  FAIL("no cell " << clip << " " << codec << " " << measure);
  throw std::logic_error("unreachable");
}

bool any_note(const Comparison& c, const std::string& part) {
  return std::any_of(c.notes.begin(), c.notes.end(), [&](const std::string& n) { return n.find(part) != std::string::npos; });
}

}  // namespace

TEST_CASE("exact U distribution equals enumeration of every rank split", "[compare][stats]") {
  for (auto [m, n] : {std::pair{1, 1}, {3, 4}, {5, 5}, {6, 8}, {2, 9}}) {
    auto q = mann_whitney_counts(static_cast<std::size_t>(m), static_cast<std::size_t>(n));
    auto e = brute_force_counts(m, n);
    REQUIRE(q.size() == e.size());
    for (std::size_t u = 0; u < q.size(); ++u) CHECK(q[u] == e[u]);
  }
  // 40 choose 20 ways in all, far beyond enumeration: the q-Pascal sums stay exact in doubles.
  auto big = mann_whitney_counts(20, 20);
  double total = 0;
  for (double c : big) total += c;
  CHECK(total == Approx(137846528820.0).epsilon(1e-12));
  CHECK(big.front() == 1);
  CHECK(big.back() == 1);
}

TEST_CASE("U test: exact p-value and the Moses interval of 5 against 5", "[compare][stats]") {
  // Every B above every A: U = 25, the most extreme of 252 splits on either side, p = 2/252.
  std::vector<double> a{10, 11, 12, 13, 14}, b{20, 21, 22, 23, 24};
  ShiftTest t = shift_test(a, b);
  CHECK(t.exact);
  CHECK(t.u == 25);
  CHECK(t.p_value == Approx(2.0 / 252));
  CHECK(t.ratio == Approx(22.0 / 12));
  // The two-sided 5 % critical value of U for 5 and 5 is 2 (published tables): the interval runs from the
  // 3rd smallest to the 3rd largest of the 25 ratios b_j / a_i.
  std::vector<double> r;
  for (double x : a)
    for (double y : b) r.push_back(y / x);
  std::sort(r.begin(), r.end());
  REQUIRE(t.ci_low);
  CHECK(*t.ci_low == Approx(r[2]));
  CHECK(*t.ci_high == Approx(r[22]));
  CHECK(t.hl_ratio == Approx(r[12]));
  CHECK(verdict_of(t, 0.03) == Verdict::slower);

  // p by brute force over the 252 splits of these ten values, for one interleaved case.
  std::vector<double> a2{1.0, 1.3, 1.6, 2.1, 2.2}, b2{1.1, 1.8, 2.5, 2.6, 3.0};
  ShiftTest t2 = shift_test(a2, b2);
  std::vector<double> pooled = a2;
  pooled.insert(pooled.end(), b2.begin(), b2.end());
  int extreme = 0, all = 0;
  const double centre = 12.5, observed = std::fabs(t2.u - centre);
  for (std::uint32_t mask = 0; mask < 1024; ++mask) {
    if (__builtin_popcount(mask) != 5) continue;
    double u = 0;
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j)
        if ((mask & (1u << j)) && !(mask & (1u << i)) && pooled[j] > pooled[i]) u += 1;
    ++all;
    if (std::fabs(u - centre) >= observed - 1e-9) ++extreme;
  }
  CHECK(all == 252);
  CHECK(t2.p_value == Approx(static_cast<double>(extreme) / all));
}

TEST_CASE("U test: ties take the normal approximation with the tie correction", "[compare][stats]") {
  std::vector<double> a, b;
  for (int i = 1; i <= 20; ++i) a.push_back(i), b.push_back(i + 10);  // values 11..20 in both
  ShiftTest t = shift_test(a, b);
  CHECK_FALSE(t.exact);
  // b_j = j + 10 exceeds a_i for i < j + 10 and ties at i = j + 10 (j ≤ 10): 145 + 10·½ + 200.
  CHECK(t.u == 350);
  CHECK(t.p_value < 1e-3);
  CHECK(t.p_value > 1e-6);
  CHECK_THROWS_AS(shift_test(std::vector<double>{1, 0}, b), std::invalid_argument);
  CHECK_THROWS_AS(shift_test(std::vector<double>{}, b), std::invalid_argument);
}

TEST_CASE("verdicts on synthetic samples: one distribution, a 10 % shift, a shift lost in noise", "[compare][stats]") {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    // Two sample sets from one distribution: same.
    auto a = costs(rng, 30, 1000, 0.02), b = costs(rng, 30, 1000, 0.02);
    ShiftTest same = shift_test(a, b);
    CHECK(verdict_of(same, 0.03) == Verdict::same);
    // Shifted by 10 %: slower, and the interval excludes 1; the other way round: faster.
    auto c = costs(rng, 30, 1100, 0.02);
    ShiftTest slow = shift_test(a, c);
    CHECK(verdict_of(slow, 0.03) == Verdict::slower);
    REQUIRE(slow.ci_low);
    CHECK(*slow.ci_low > 1);
    CHECK(slow.ratio == Approx(1.1).epsilon(0.03));
    CHECK(*slow.ci_low <= slow.hl_ratio);
    CHECK(slow.hl_ratio <= *slow.ci_high);
    CHECK(slow.p_value < 1e-6);
    CHECK(verdict_of(shift_test(c, a), 0.03) == Verdict::faster);
  }
  // Identical distributions in 5 % noise: the 95 % interval excludes 1 for about 1 pair in 20 and the verdict
  // stays `same` for at least 95 %. A 1 % drift in 0.5 % noise (two runs of one binary on a drifting machine):
  // the bare interval excludes 1 nearly always, the 3 % floor keeps every verdict `same`. A true 1 % shift in
  // 5 % noise is `same` for most pairs (a `slower` one needs its whole interval above 1.03).
  int bare_null = 0, same_null = 0, bare_drift = 0, same_drift = 0, same_small = 0, faster_small = 0;
  const int trials = 200;
  for (int seed = 0; seed < trials; ++seed) {
    Rng rng(1000 + static_cast<std::uint64_t>(seed));
    ShiftTest null = shift_test(costs(rng, 30, 1000, 0.05), costs(rng, 30, 1000, 0.05));
    bare_null += *null.ci_low > 1 || *null.ci_high < 1;
    same_null += verdict_of(null, 0.03) == Verdict::same;
    ShiftTest drift = shift_test(costs(rng, 30, 1000, 0.005), costs(rng, 30, 1010, 0.005));
    bare_drift += *drift.ci_low > 1;
    same_drift += verdict_of(drift, 0.03) == Verdict::same;
    Verdict small = verdict_of(shift_test(costs(rng, 30, 1000, 0.05), costs(rng, 30, 1010, 0.05)), 0.03);
    same_small += small == Verdict::same;
    faster_small += small == Verdict::faster;
  }
  CAPTURE(bare_null, same_null, bare_drift, same_drift, same_small, faster_small);
  CHECK(bare_null > 0);
  CHECK(bare_null <= trials / 10);
  CHECK(same_null >= trials * 95 / 100);
  CHECK(bare_drift >= trials * 9 / 10);
  CHECK(same_drift == trials);
  CHECK(same_small >= trials * 3 / 4);
  CHECK(faster_small == 0);
  // A real but small shift (2 % in 0.1 % noise): the interval excludes 1, the noise floor keeps it `same`,
  // and a 1 % floor lets it through.
  Rng rng(99);
  auto a = costs(rng, 20, 1000, 0.001), b = costs(rng, 20, 1020, 0.001);
  ShiftTest t = shift_test(a, b);
  REQUIRE(t.ci_low);
  CHECK(*t.ci_low > 1);
  CHECK(verdict_of(t, 0.03) == Verdict::same);
  CHECK(verdict_of(t, 0.01) == Verdict::slower);
  // The interval, not the estimate, must clear the floor: 0.969 [0.938, 0.9996] (two back-to-back runs of one
  // binary here) is no claim, though its estimate lies 3.1 % out; [0.95, 0.965] and [1.035, 1.2] are.
  CHECK(verdict_of(0.938, 0.9996, 0.03) == Verdict::same);
  CHECK(excludes_one_within_floor(0.938, 0.9996, 0.03));
  CHECK(verdict_of(0.95, 0.965, 0.03) == Verdict::faster);
  CHECK(verdict_of(1.035, 1.2, 0.03) == Verdict::slower);
  CHECK(verdict_of(1.025, 1.2, 0.03) == Verdict::same);
  CHECK_FALSE(excludes_one_within_floor(0.99, 1.01, 0.03));
  CHECK_FALSE(excludes_one_within_floor(1.035, 1.2, 0.03));
  // 3 against 3 cannot reach 95 %: no interval, verdict unknown.
  ShiftTest few = shift_test(std::vector<double>{1, 2, 3}, std::vector<double>{10, 20, 30});
  CHECK_FALSE(few.ci_low);
  CHECK(verdict_of(few, 0.03) == Verdict::unknown);
}

TEST_CASE("compare runs: TSC ticks of two rates compare in seconds", "[compare][runs]") {
  auto dir = test::scratch_dir("compare-tsc");
  Rng rng(7);
  // 1000 ns per frame on both machines: 2000 ticks at 2 GHz, 3000 ticks at 3 GHz.
  auto tsc = [](std::vector<double> v) {
    return FakeCell{"02_03", "mpeg4", "decode_tsc_ticks_per_frame", "ticks", "tsc", std::move(v)};
  };
  write_run(dir / "a", "c1", 2e9, {"02_03"}, {{"fps33", {tsc(costs(rng, 25, 2000, 0.01))}}});
  write_run(dir / "b", "c1", 3e9, {"02_03"}, {{"fps33", {tsc(costs(rng, 25, 3000, 0.01))}}});
  write_run(dir / "c", "c1", 3e9, {"02_03"}, {{"fps33", {tsc(costs(rng, 25, 3300, 0.01))}}});
  write_run(dir / "d", "c1", std::nullopt, {"02_03"}, {{"fps33", {tsc(costs(rng, 25, 3000, 0.01))}}});
  Comparison ab = compare_runs({dir / "a", dir / "b"});
  const auto& c = cell_of(ab, "02_03", "mpeg4", "decode_tsc_ticks_per_frame");
  CHECK(c.unit == "ns");
  CHECK(*c.median_a == Approx(1000).epsilon(0.01));
  CHECK(*c.median_b == Approx(1000).epsilon(0.01));
  CHECK(*c.ratio == Approx(1.0).epsilon(0.01));  // in ticks it would be 1.5
  CHECK(c.verdict == Verdict::same);
  CHECK_THAT(c.note, Catch::Contains("TSC rates differ"));
  Comparison ac = compare_runs({dir / "a", dir / "c"});
  CHECK(*ac.cells.at(0).ratio == Approx(1.1).epsilon(0.02));
  CHECK(ac.cells.at(0).verdict == Verdict::slower);
  // Without tsc_hz there are no seconds, so no ratio.
  Comparison ad = compare_runs({dir / "a", dir / "d"});
  CHECK_FALSE(ad.cells.at(0).ratio);
  CHECK(ad.cells.at(0).verdict == Verdict::unknown);
  CHECK_THAT(ad.cells.at(0).note, Catch::Contains("no tsc_hz"));
}

TEST_CASE("compare runs: intersection of folders, clips and cells, with what was left out named", "[compare][runs]") {
  auto dir = test::scratch_dir("compare-intersect");
  Rng rng(11);
  write_run(dir / "a", "aaaa", 2e9, {"02_03", "02_01"},
            {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 10, 5000, 0.01)),
                        cpu_cell("02_03", "bai8", costs(rng, 10, 80, 0.01)),
                        cpu_cell("02_01", "mpeg4", costs(rng, 10, 4000, 0.01))}},
             {"native", {cpu_cell("02_03", "mpeg4", costs(rng, 10, 3000, 0.01))}}});
  write_run(dir / "b", "bbbb", 2e9, {"02_03", "05_02"},
            {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 10, 5000, 0.01)),
                        cpu_cell("05_02", "mpeg4", costs(rng, 10, 9000, 0.01))}}});
  Comparison c = compare_runs({dir / "a", dir / "b"});
  REQUIRE(c.cells.size() == 1);
  CHECK(c.cells[0].clip == "02_03");
  CHECK(c.cells[0].codec == "mpeg4");
  CHECK(c.cells[0].n_a == 10);
  CHECK(c.cells[0].n_b == 10);
  CHECK(c.cells[0].verdict == Verdict::same);
  CHECK(any_note(c, "different commits"));
  CHECK(any_note(c, "clips 02_01"));
  CHECK(any_note(c, "clips 05_02"));
  CHECK(any_note(c, "folder native/"));
  CHECK(any_note(c, "02_03 bai8 decode_cpu_ns_per_frame"));
  CHECK_FALSE(any_note(c, "05_02 mpeg4"));  // a clip only B holds is named once, not per cell

  // Outputs carry the agreed columns and the notes.
  CsvTable t = c.table();
  for (const char* col : {"ratio", "ratio_ci_low", "ratio_ci_high", "verdict", "n_a", "n_b", "p_value", "meter"})
    CHECK_NOTHROW(t.column(col));
  CHECK(t.at(0, "verdict") == "same");
  auto j = c.json();
  CHECK(j["cells"].size() == 1);
  CHECK(j["cells"][0]["verdict"] == "same");
  CHECK(j["notes"].size() == c.notes.size());
  CHECK_THAT(c.markdown(), Catch::Contains("| fps33 |") && Catch::Contains("different commits"));

  // The same clip with other bytes is refused.
  write_run(dir / "e", "aaaa", 2e9, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", {1, 2, 3})}}});
  auto mj = nlohmann::json::parse(std::ifstream(dir / "e" / "machine.json"));
  mj["data"][0]["xxh64"] = "other";
  std::ofstream(dir / "e" / "machine.json") << mj.dump();
  CHECK_THROWS_AS(compare_runs({dir / "a", dir / "e"}), UsageError);
}

TEST_CASE("compare runs: a run without samples.csv falls back to medians, verdict unknown", "[compare][runs]") {
  auto dir = test::scratch_dir("compare-old");
  Rng rng(5);
  write_run(dir / "new", "c1", 2e9, {"02_03"},
            {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 9, 5000, 0.01)),
                        {"02_03", "mpeg4", "decode_wall_ns_per_frame", "ns", "steady_clock", {5100, 5200, 5300}}}}});
  write_run(dir / "old", "c0", 2e9, {"02_03"}, {{"fps33", {}}});
  fs::remove(dir / "old" / "fps33" / "samples.csv");
  std::ofstream(dir / "old" / "fps33" / "table2.csv")
      << "motion,clip,frames,bai8_nd,mpeg4_decode_cycles_per_frame,mpeg4_decode_cycles_source,mpeg4_decode_ns_per_frame\n"
         "jog,02_03,48,12,8000,measured:tsc reference cycles at 2000000000 Hz,4000\n";
  Comparison c = compare_runs({dir / "old", dir / "new"});
  const auto& wall = cell_of(c, "02_03", "mpeg4", "decode_wall_ns_per_frame");
  CHECK(wall.verdict == Verdict::unknown);
  CHECK(*wall.ratio == Approx(5200.0 / 4000));
  CHECK_FALSE(wall.ci_low);
  CHECK(wall.motion == "jog");
  CHECK(any_note(c, "no samples.csv"));
  CHECK(any_note(c, "decode_cpu_ns_per_frame"));  // only in the new run: named as left out
  CHECK(any_note(c, "decode_tsc_ticks_per_frame"));

  // A malformed sample is bad input, with its line.
  std::ofstream(dir / "new" / "fps33" / "samples.csv", std::ios::app) << "02_03,mpeg4,decode_cpu_ns_per_frame,ns,x,9,fast\n";
  try {
    compare_runs({dir / "old", dir / "new"});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.position() == 14);
    CHECK_THAT(e.reason(), Catch::Contains("not a finite number"));
  }
}

TEST_CASE("compare CLI: --json, --markdown, --threshold and compare.csv", "[compare][cli]") {
  auto dir = test::scratch_dir("compare-cli");
  Rng rng(3);
  write_run(dir / "a", "c1", 2e9, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 20, 1000, 0.002))}}});
  write_run(dir / "b", "c1", 2e9, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 20, 1020, 0.002))}}});
  const std::string bin = std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench compare ";
  const std::string runs = (dir / "a").string() + " " + (dir / "b").string() + " -o " + (dir / "cmp.csv").string();
  auto capture = [](const std::string& cmd, int& rc) {
    const test::ShellResult r = test::run_command(cmd + " 2>/dev/null");
    rc = r.code;
    return r.out;
  };
  int rc = -1;
  auto j = nlohmann::json::parse(capture(bin + "--json " + runs, rc));
  CHECK(rc == 0);
  REQUIRE(j["cells"].size() == 1);
  CHECK(j["cells"][0]["verdict"] == "same");  // a 2 % shift is under the default 3 % floor
  CHECK(j["threshold"] == Approx(0.03));
  j = nlohmann::json::parse(capture(bin + "--json --threshold 1 " + runs, rc));
  CHECK(j["cells"][0]["verdict"] == "slower");
  CHECK(read_csv(dir / "cmp.csv").at(0, "verdict") == "slower");
  CHECK_THAT(capture(bin + "--markdown " + runs, rc), Catch::Contains("| fps33 | 02_03 | mpeg4 |"));
  capture(bin + "--threshold -1 " + runs, rc);
  CHECK(rc == 2);
  capture(bin + "--json --markdown " + runs, rc);
  CHECK(rc == 2);
}

TEST_CASE("compare runs: a shift every codec shares is named as the machine's, one codec's is not", "[compare][runs]") {
  const auto dir = bap::test::scratch_dir("compare-common-shift");
  Rng rng(11);
  const std::vector<std::string> codecs = {"mpeg4", "mpeg4-fast", "bai8", "bai_packed", "bounded-rans"};
  const std::vector<double> base = {20000, 7000, 9, 9.5, 150};
  auto run = [&](const fs::path& d, const std::vector<double>& scale) {
    std::vector<FakeCell> cells;
    for (std::size_t k = 0; k < codecs.size(); ++k)
      cells.push_back(cpu_cell("02_03", codecs[k], costs(rng, 24, base[k] * scale[k], 0.005)));
    write_run(d, "c1", 2e9, {"02_03"}, {{"fps33", cells}});
  };
  run(dir / "a", {1, 1, 1, 1, 1});
  run(dir / "slow-machine", {1.3, 1.25, 1.28, 1.31, 1.2});  // every codec about 28 % slower
  run(dir / "one-codec", {1, 1, 1.3, 1, 1});                 // only bai8 changed
  const Comparison all = compare_runs({dir / "a", dir / "slow-machine"});
  for (const auto& c : codecs) CHECK(cell_of(all, "02_03", c, "decode_cpu_ns_per_frame").verdict == Verdict::slower);
  CHECK(any_note(all, "5 of 5 cells are slower"));
  CHECK(any_note(all, "the machine's"));
  const Comparison one = compare_runs({dir / "a", dir / "one-codec"});
  CHECK(cell_of(one, "02_03", "bai8", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
  CHECK_FALSE(any_note(one, "the machine's"));
}

TEST_CASE("Student-t quantiles match the printed tables", "[compare][stats]") {
  // two-sided 95 % (and one 99 %) values, as statistics tables print them to six places
  CHECK(report::student_t_quantile(0.95, 1) == Approx(12.706205).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.95, 2) == Approx(4.302653).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.95, 4) == Approx(2.776445).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.95, 5) == Approx(2.570582).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.95, 10) == Approx(2.228139).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.95, 30) == Approx(2.042272).epsilon(1e-5));
  CHECK(report::student_t_quantile(0.99, 4) == Approx(4.604095).epsilon(1e-5));
  CHECK_THROWS(report::student_t_quantile(0.95, 0));
}

namespace {
// Samples of `rounds.size()` rounds, 20 a round, round k at level[k] × median with 0.3 % noise inside.
FakeCell round_cell(Rng& rng, const std::string& codec, double median, const std::vector<double>& level, bool label = true) {
  FakeCell c = cpu_cell("02_03", codec, {});
  for (std::size_t k = 0; k < level.size(); ++k)
    for (double v : costs(rng, 20, median * level[k], 0.003)) {
      c.values.push_back(v);
      if (label) c.rounds.push_back(static_cast<int>(k) + 1);
    }
  return c;
}
}  // namespace

TEST_CASE("compare: rounds that disagree widen the interval — rounds that agree keep a real shift", "[compare][runs]") {
  const auto dir = bap::test::scratch_dir("compare-rounds");
  Rng rng(5);
  // Moments of one run differ by ±5 %: B is 4 % dearer overall, which those moments cannot tell from noise.
  const std::vector<double> moments_a = {1.00, 1.05, 0.95}, moments_b = {1.04 * 0.97, 1.04 * 1.03, 1.04 * 1.00};
  write_run(dir / "a", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, moments_a)}}});
  write_run(dir / "b", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, moments_b)}}});
  const CompareCell c = cell_of(compare_runs({dir / "a", dir / "b"}), "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(c.rounds_a == 3);
  CHECK(c.rounds_b == 3);
  CHECK(c.verdict == Verdict::same);
  REQUIRE(c.ci_low);
  CHECK(*c.ci_low < 1);
  // The same samples without round labels: the pooled samples alone call it slower.
  rng = Rng(5);
  write_run(dir / "a0", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, moments_a, false)}}});
  write_run(dir / "b0", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, moments_b, false)}}});
  const CompareCell pooled = cell_of(compare_runs({dir / "a0", dir / "b0"}), "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(pooled.rounds_a == 0);
  REQUIRE(pooled.ci_low);
  CAPTURE(*pooled.ratio, *pooled.ci_low, *pooled.ci_high);
  CHECK(*pooled.ci_low > 1);
  CompareOptions one_pct;
  one_pct.threshold = 0.01;
  CHECK(cell_of(compare_runs({dir / "a0", dir / "b0"}, one_pct), "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict ==
        Verdict::slower);
  CHECK(cell_of(compare_runs({dir / "a", dir / "b"}, one_pct), "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict ==
        Verdict::same);
  // Rounds that agree (±0.5 %) leave a 10 % shift slower.
  write_run(dir / "c", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, {1.0, 1.005, 0.995})}}});
  write_run(dir / "d", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 22000, {0.995, 1.0, 1.005})}}});
  const CompareCell real = cell_of(compare_runs({dir / "c", dir / "d"}), "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(real.verdict == Verdict::slower);
  CHECK(*real.ratio == Approx(1.1).epsilon(0.01));
  // Consistent rounds 3.6 % apart: the interval excludes 1 but not the 3 % floor, so `same`, and a note says
  // a shift that small is not claimed; a 1 % floor claims it.
  write_run(dir / "e", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20000, {1.0, 1.003, 0.997})}}});
  write_run(dir / "f", "c1", 2e9, {"02_03"}, {{"fps33", {round_cell(rng, "mpeg4", 20720, {0.997, 1.0, 1.003})}}});
  const Comparison small = compare_runs({dir / "e", dir / "f"});
  const CompareCell& near = cell_of(small, "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  REQUIRE(near.ci_low);
  CAPTURE(*near.ratio, *near.ci_low, *near.ci_high);
  CHECK(*near.ratio > 1.03);
  CHECK(*near.ci_low > 1);
  CHECK(*near.ci_low < 1.03);
  CHECK(near.verdict == Verdict::same);
  CHECK_THAT(near.note, Catch::Contains("reaches within the 3 % noise floor"));
  CompareOptions tight;
  tight.threshold = 0.01;
  CHECK(cell_of(compare_runs({dir / "e", dir / "f"}, tight), "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict ==
        Verdict::slower);
}

TEST_CASE("compare: the speed probe divides away the machine's change on one CPU type, not between two — a machine that changed gives no verdict within its reach", "[compare][runs]") {
  const auto dir = bap::test::scratch_dir("compare-probe");
  Rng rng(17);
  const std::vector<std::string> codecs = {"mpeg4", "bai8", "bounded-rans"};
  const std::vector<double> base = {20000, 9, 150};
  auto run = [&](const fs::path& d, const std::vector<double>& scale, double probe, const std::string& cpu) {
    std::vector<FakeCell> cells;
    for (std::size_t k = 0; k < codecs.size(); ++k)
      cells.push_back(cpu_cell("02_03", codecs[k], costs(rng, 24, base[k] * scale[k], 0.005)));
    cells.push_back({"02_03", "speed-probe", "probe_cpu_ns_per_pass", "ns", "thread-cputime", costs(rng, 24, 70000 * probe, 0.005)});
    write_run(d, "c1", 2e9, {"02_03"}, {{"fps33", cells}}, cpu);
  };
  run(dir / "a", {1, 1, 1}, 1, "Test CPU");
  run(dir / "slow", {1.28, 1.26, 1.30}, 1.28, "Test CPU");        // the machine, 28 % slower: probe too
  run(dir / "bai8", {1, 1.3, 1}, 1, "Test CPU");                  // the code: bai8 only
  run(dir / "both", {1.1, 2.6, 1.1}, 1.1, "Test CPU");            // the machine 10 % slower, and bai8 2x
  run(dir / "other-cpu", {1.28, 1.26, 1.30}, 1.28, "Other CPU");  // another CPU type
  {
    const Comparison c = compare_runs({dir / "a", dir / "slow"});
    for (const auto& codec : codecs) {
      const CompareCell& x = cell_of(c, "02_03", codec, "decode_cpu_ns_per_frame");
      INFO(codec);
      CHECK(x.basis == "adjusted");
      CHECK(*x.probe_ratio == Approx(1.28).epsilon(0.01));
      CHECK(*x.adjusted_ratio == Approx(1.0).epsilon(0.025));
      CHECK(*x.adjusted_ci_low < *x.adjusted_ratio);
      CHECK(*x.adjusted_ci_high > *x.adjusted_ratio);
      // Near 1 once divided; but the machine changed, so no verdict, and the note says why.
      CHECK(x.verdict == Verdict::unknown);
      CHECK(x.note.find("the machine changed speed") != std::string::npos);
      CHECK(*x.ratio > 1.2);  // the raw ratio stays as measured
    }
    // The probe measures the machine: its ratio is reported as state, not given a verdict.
    const CompareCell& probe = cell_of(c, "02_03", "speed-probe", "probe_cpu_ns_per_pass");
    CHECK(probe.verdict == Verdict::state);
    CHECK(*probe.ratio > 1.2);
    CHECK_THAT(probe.note, Catch::Contains("times the machine, not the code"));
    CHECK(any_note(c, "speed probe"));
  }
  {
    const Comparison c = compare_runs({dir / "a", dir / "bai8"});
    CHECK(cell_of(c, "02_03", "bai8", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::same);
  }
  {
    // A change far beyond what the machine's own 10 % could explain keeps its verdict; the rest are unknown.
    const Comparison c = compare_runs({dir / "a", dir / "both"});
    CHECK(cell_of(c, "02_03", "bai8", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::unknown);
  }
  {
    CompareOptions never;
    never.adjust = ProbeAdjust::never;
    const Comparison c = compare_runs({dir / "a", dir / "slow"}, never);
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").basis == "raw");
  }
  {
    const Comparison c = compare_runs({dir / "a", dir / "other-cpu"});
    const CompareCell& x = cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame");
    CHECK(x.basis == "raw");
    CHECK_FALSE(x.adjusted_ratio);
    CHECK(x.verdict == Verdict::slower);  // between CPUs the difference is the answer
    CHECK(any_note(c, "different CPU types"));
    CompareOptions always;
    always.adjust = ProbeAdjust::always;
    CHECK(cell_of(compare_runs({dir / "a", dir / "other-cpu"}, always), "02_03", "mpeg4", "decode_cpu_ns_per_frame").basis ==
          "adjusted");
  }
}

TEST_CASE("compare: noise runs of one binary widen each cell by their between-run spread", "[compare][runs]") {
  const auto dir = bap::test::scratch_dir("compare-noise");
  Rng rng(23);
  // Samples whose median is exactly `median`: an odd count, symmetric multipliers around 1.
  auto exact = [](double median) {
    std::vector<double> v;
    for (double m : {0.99, 0.995, 0.998, 1.0, 1.002, 1.005, 1.01}) v.push_back(median * m);
    return v;
  };
  // Four runs of one binary whose run effects on mpeg4 are 1, 1.08, 0.95, 1.03; bai8 stays within 0.5 %.
  const std::vector<double> effects = {1.0, 1.08, 0.95, 1.03};
  std::vector<fs::path> noise;
  for (std::size_t k = 0; k < effects.size(); ++k) {
    noise.push_back(dir / fmt::format("n{}", k));
    write_run(noise.back(), "same-binary", 2e9, {"02_03"},
              {{"fps33", {cpu_cell("02_03", "mpeg4", exact(20000 * effects[k])),
                          cpu_cell("02_03", "bai8", exact(9 * (1 + 0.005 * static_cast<double>(k % 2))))}}});
  }
  // Back-to-back runs A and B of that binary: mpeg4's run effect moved 9 %, bai8 is 30 % dearer (the code).
  write_run(dir / "b", "same-binary", 2e9, {"02_03"},
            {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 30, 21800, 0.003)),
                        cpu_cell("02_03", "bai8", costs(rng, 30, 11.7, 0.003)),
                        cpu_cell("02_03", "bounded-rans", costs(rng, 30, 150, 0.003))}}});
  write_run(dir / "a", "same-binary", 2e9, {"02_03"},
            {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 30, 20000, 0.003)),
                        cpu_cell("02_03", "bai8", costs(rng, 30, 9, 0.003)),
                        cpu_cell("02_03", "bounded-rans", costs(rng, 30, 150, 0.003))}}});

  // Alone, the two runs' samples call mpeg4's run effect a slowdown.
  const Comparison alone = compare_runs({dir / "a", dir / "b"});
  CHECK(cell_of(alone, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
  CHECK(cell_of(alone, "02_03", "mpeg4", "decode_cpu_ns_per_frame").noise_runs == 0);

  CompareOptions o;
  o.noise_runs = noise;
  const Comparison c = compare_runs({dir / "a", dir / "b"}, o);
  const CompareCell& mp = cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(mp.verdict == Verdict::same);
  CHECK(mp.noise_runs == 4);
  // By hand: the sample standard deviation of log(effects), times √2 and t(3, 97.5 %) = 3.182446.
  double mean = 0, ss = 0;
  for (double e : effects) mean += std::log(e) / 4;
  for (double e : effects) ss += (std::log(e) - mean) * (std::log(e) - mean);
  const double half = 3.182446 * std::sqrt(2.0) * std::sqrt(ss / 3);
  REQUIRE(mp.noise_factor);
  CHECK(*mp.noise_factor == Approx(std::exp(half)).epsilon(1e-5));
  REQUIRE(mp.ci_low);
  CHECK(std::log(*mp.ratio / *mp.ci_low) >= half);  // the interval holds at least the between-run allowance
  // A 30 % change far beyond bai8's between-run spread stays a claim.
  CHECK(cell_of(c, "02_03", "bai8", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
  CHECK(*cell_of(c, "02_03", "bai8", "decode_cpu_ns_per_frame").noise_factor < 1.02);
  // A cell the noise runs lack is judged on the two runs alone, and says so.
  const CompareCell& br = cell_of(c, "02_03", "bounded-rans", "decode_cpu_ns_per_frame");
  CHECK(br.noise_runs == 0);
  CHECK_FALSE(br.noise_factor);
  CHECK_THAT(br.note, Catch::Contains("not in the noise runs"));
  CHECK(any_note(c, "spread between 4 runs of commit same-binary"));
  c.table().write(dir / "cmp.csv");
  CHECK(read_csv(dir / "cmp.csv").at(0, "noise_runs") == "4");

  // Misuse: one run, two binaries, another CPU, or a compared run among them.
  CompareOptions one;
  one.noise_runs = {noise[0]};
  CHECK_THROWS_AS(compare_runs({dir / "a", dir / "b"}, one), UsageError);
  write_run(dir / "other-commit", "another-binary", 2e9, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", exact(20000))}}});
  CompareOptions mixed;
  mixed.noise_runs = {noise[0], noise[1], dir / "other-commit"};
  CHECK_THROWS_WITH(compare_runs({dir / "a", dir / "b"}, mixed), Catch::Contains("of one binary"));
  write_run(dir / "other-cpu", "same-binary", 2e9, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", exact(20000))}}},
            "Other CPU");
  CompareOptions cpu;
  cpu.noise_runs = {noise[0], dir / "other-cpu"};
  CHECK_THROWS_WITH(compare_runs({dir / "a", dir / "b"}, cpu), Catch::Contains("another machine's"));
  CompareOptions self;
  self.noise_runs = {noise[0], dir / "b"};
  CHECK_THROWS_WITH(compare_runs({dir / "a", dir / "b"}, self), Catch::Contains("is also compared"));

  // The CLI: --noise-runs takes a comma-separated list; one run is a usage error (exit 2).
  const std::string bin = std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench compare --json -o " +
                          (dir / "cli.csv").string() + " " + (dir / "a").string() + " " + (dir / "b").string();
  std::string list;
  for (const auto& n : noise) list += (list.empty() ? "" : ",") + n.string();
  const test::ShellResult ok = test::run_command(bin + " --noise-runs " + list + " 2>/dev/null");
  REQUIRE(ok.code == 0);
  const auto j = nlohmann::json::parse(ok.out);
  CHECK(j["noise_runs"].size() == 4);
  CHECK(j["cells"][0]["noise_runs"] == 4);
  CHECK(j["cells"][0]["verdict"] == "same");
  CHECK(test::run_command(bin + " --noise-runs " + noise[0].string() + " 2>&1").code == 2);
}

TEST_CASE("compare: with the speed probe, noise runs are learned on the probe-adjusted basis", "[compare][runs]") {
  const auto dir = bap::test::scratch_dir("compare-noise-probe");
  Rng rng(29);
  // The machine's speed moves mpeg4 and the probe together by up to 6 % between noise runs; relative to
  // the probe, mpeg4 moves under 0.5 %. The adjusted spread, which the verdict judges, is the small one.
  const std::vector<double> machine = {1.0, 1.06, 0.98, 1.03}, own = {1.0, 1.004, 0.997, 1.002};
  std::vector<fs::path> noise;
  auto cells = [&](double m, double o) {
    return std::vector<FakeCell>{
        cpu_cell("02_03", "mpeg4", costs(rng, 31, 20000 * m * o, 0.001)),
        {"02_03", "speed-probe", "probe_cpu_ns_per_pass", "ns", "thread-cputime", costs(rng, 31, 70000 * m, 0.001)}};
  };
  for (std::size_t k = 0; k < machine.size(); ++k) {
    noise.push_back(dir / fmt::format("n{}", k));
    write_run(noise.back(), "c1", 2e9, {"02_03"}, {{"fps33", cells(machine[k], own[k])}});
  }
  write_run(dir / "a", "c1", 2e9, {"02_03"}, {{"fps33", cells(1.0, 1.0)}});
  write_run(dir / "b", "c1", 2e9, {"02_03"}, {{"fps33", cells(1.0, 1.06)}});  // the code, 6 % dearer
  CompareOptions o;
  o.noise_runs = noise;
  const CompareCell x = cell_of(compare_runs({dir / "a", dir / "b"}, o), "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(x.basis == "adjusted");
  CAPTURE(*x.adjusted_ratio, *x.adjusted_ci_low, *x.adjusted_ci_high);
  REQUIRE(x.noise_factor);
  CHECK(*x.noise_factor < 1.03);  // raw medians spread 6 %: their factor exceeds 1.1
  CHECK(x.verdict == Verdict::slower);
  // A fifth noise run whose clip ran in the VM's slow state (probe 1.25×, mpeg4 1.3× beyond it) is left
  // out of that clip's spread, by name, rather than widening it by its state.
  write_run(dir / "slow", "c1", 2e9, {"02_03"}, {{"fps33", cells(1.25, 1.3)}});
  CompareOptions five = o;
  five.noise_runs.push_back(dir / "slow");
  const Comparison c5 = compare_runs({dir / "a", dir / "b"}, five);
  const CompareCell& x5 = cell_of(c5, "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(x5.noise_runs == 4);
  CHECK(*x5.noise_factor == Approx(*x.noise_factor));
  CHECK(x5.verdict == Verdict::slower);
  CHECK(any_note(c5, "slow fps33/ 02_03 (probe 1.23"));  // 1.25 / the others' median 1.015
  o.adjust = ProbeAdjust::never;
  const CompareCell raw = cell_of(compare_runs({dir / "a", dir / "b"}, o), "02_03", "mpeg4", "decode_cpu_ns_per_frame");
  CHECK(raw.basis == "raw");
  CHECK(*raw.noise_factor > 1.1);
  CHECK(raw.verdict == Verdict::same);
}

namespace {

// One run's cells of clip 02_03 in one machine state: decodes of mpeg4 and bai8, the speed probe, bai8's
// encode; `scale` multiplies the decodes (per codec), `encode` the encode, `probe` the probe.
std::vector<FakeCell> state_cells(Rng& rng, const std::map<std::string, double>& state, double mpeg4, double bai8,
                                  double encode, double probe = 1) {
  std::vector<FakeCell> cells = {cpu_cell("02_03", "mpeg4", costs(rng, 24, 20000 * mpeg4, 0.004)),
                                 cpu_cell("02_03", "bai8", costs(rng, 24, 9 * bai8, 0.004))};
  cells.push_back({"02_03", "speed-probe", "probe_cpu_ns_per_pass", "ns", "thread-cputime", costs(rng, 24, 70000 * probe, 0.004)});
  cells.push_back({"02_03", "bai8", "encode_wall_ms", "ms", "steady_clock", costs(rng, 12, 14 * encode, 0.01)});
  for (auto& c : cells) c.state = state;
  return cells;
}

const std::map<std::string, double> kIdle = {{"steal_pct", 0.1}, {"load_1min", 0.9}, {"running_tasks", 1.05},
                                             {"involuntary_switches", 0.01}, {"context_switches", 0.02},
                                             {"cpu_migrations", 0}};

}  // namespace

TEST_CASE("compare: cells whose runs were timed in different machine states get unknown, naming the signal and both values",
          "[compare][runs][state]") {
  const auto dir = bap::test::scratch_dir("compare-state");
  Rng rng(29);
  auto busy = kIdle;
  busy["running_tasks"] = 2.02;  // one busy loop beside the run
  auto steal = kIdle;
  steal["steal_pct"] = 8.5;
  auto jitter = kIdle;  // idle again, with the small moves of idle runs back to back
  jitter["running_tasks"] = 1.3;
  jitter["load_1min"] = 1.2;
  jitter["involuntary_switches"] = 0.06;
  write_run(dir / "a", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, kIdle, 1, 1, 1)}});
  write_run(dir / "a2", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, jitter, 1, 1, 1)}});
  // Busy: the decodes and probe hardly move, the encode 1.6x (as measured beside a busy loop here).
  write_run(dir / "busy", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, busy, 1.01, 1.0, 1.6, 0.99)}});
  write_run(dir / "steal", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, steal, 1.0, 1.0, 1.0)}});
  write_run(dir / "change", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, jitter, 1.0, 1.5, 1.0)}});
  write_run(dir / "old", "c1", 2e9, {"02_03"}, {{"fps33", state_cells(rng, {}, 1.0, 1.0, 1.0)}});

  SECTION("one state: verdicts as before") {
    const Comparison c = compare_runs({dir / "a", dir / "a2"});
    for (const auto& x : c.cells) {
      INFO(x.codec << " " << x.measure << ": " << x.note);
      CHECK(x.state_differs.empty());
      CHECK(x.verdict == (x.codec == "speed-probe" ? Verdict::state : Verdict::same));
      CHECK(x.state_a.at("running_tasks") == Approx(1.05));
      CHECK(x.state_b.at("running_tasks") == Approx(1.3));
    }
  }
  SECTION("running tasks differ: every judged cell unknown, the encode's 1.6x not claimed") {
    const Comparison c = compare_runs({dir / "a", dir / "busy"});
    for (const auto& x : c.cells) {
      INFO(x.codec << " " << x.measure << ": " << x.note);
      if (x.codec == "speed-probe") {
        CHECK(x.verdict == Verdict::state);
        continue;
      }
      CHECK(x.verdict == Verdict::unknown);
      CHECK(x.state_differs == std::vector<std::string>{"running_tasks"});
      CHECK_THAT(x.note, Catch::Contains("running tasks 1.05 in A, 2.02 in B"));
    }
    CHECK(*cell_of(c, "02_03", "bai8", "encode_wall_ms").ratio > 1.5);  // the ratio is still reported
    CHECK(any_note(c, "running_tasks (3 cells)"));
    // The same runs judged without the state (as before this rule): the encode is claimed slower.
    const Comparison without = compare_runs({dir / "a", dir / "old"});
    CHECK(any_note(without, "no machine state in"));
  }
  SECTION("steal differs") {
    const Comparison c = compare_runs({dir / "a", dir / "steal"});
    const CompareCell& x = cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame");
    CHECK(x.verdict == Verdict::unknown);
    CHECK_THAT(x.note, Catch::Contains("steal % 0.1 in A, 8.5 in B"));
  }
  SECTION("a real change in one state is still found") {
    const Comparison c = compare_runs({dir / "a", dir / "change"});
    CHECK(cell_of(c, "02_03", "bai8", "decode_cpu_ns_per_frame").verdict == Verdict::slower);
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::same);
  }
  SECTION("a run without state columns is judged without the rule, and says so") {
    const Comparison c = compare_runs({dir / "a", dir / "old"});
    CHECK(cell_of(c, "02_03", "mpeg4", "decode_cpu_ns_per_frame").verdict == Verdict::same);
    CHECK(any_note(c, "no machine state in"));
  }
}

TEST_CASE("compare: the state rule's thresholds", "[compare][state]") {
  auto diff = [](CellState a, CellState b) {
    std::vector<std::string> s;
    for (const auto& d : state_differences(a, b)) s.push_back(d.signal);
    return s;
  };
  CHECK(diff({{"load_1min", 0.2}}, {{"load_1min", 1.3}}) == std::vector<std::string>{"load_1min"});
  CHECK(diff({{"load_1min", 0.9}}, {{"load_1min", 1.4}}).empty());
  CHECK(diff({{"running_tasks", 1.05}}, {{"running_tasks", 2.02}}) == std::vector<std::string>{"running_tasks"});
  CHECK(diff({{"running_tasks", 1.05}}, {{"running_tasks", 1.45}}).empty());
  // However crowded the machine, a task more is another state (16.5 against 20 here claimed a change that
  // was not there when a factor rule let them count as one).
  CHECK(diff({{"running_tasks", 16.5}}, {{"running_tasks", 20.1}}) == std::vector<std::string>{"running_tasks"});
  CHECK(diff({{"running_tasks", 4}}, {{"running_tasks", 5}}) == std::vector<std::string>{"running_tasks"});
  CHECK(diff({{"steal_pct", 0.0}}, {{"steal_pct", 1.9}}).empty());
  CHECK(diff({{"steal_pct", 0.0}}, {{"steal_pct", 2.1}}) == std::vector<std::string>{"steal_pct"});
  // Switches near zero: a tenth of a switch per sample apart, and one side twice the other.
  CHECK(diff({{"involuntary_switches", 0.01}}, {{"involuntary_switches", 0.08}}).empty());
  CHECK(diff({{"involuntary_switches", 0.01}}, {{"involuntary_switches", 0.3}}) ==
        std::vector<std::string>{"involuntary_switches"});
  CHECK(diff({{"involuntary_switches", 2.0}}, {{"involuntary_switches", 2.5}}).empty());
  CHECK(diff({{"cpu_mhz", 2994}}, {{"cpu_mhz", 2400}}) == std::vector<std::string>{"cpu_mhz"});
  CHECK(diff({{"cpu_mhz", 2994}}, {{"cpu_mhz", 2980}}).empty());
  CHECK(diff({{"running_tasks", 1.0}}, {}).empty());  // one side lacks it: not compared
  CHECK(summarize_state({{"steal_pct", {1, 2, 6}}, {"cpu_mhz", {}}}) == CellState{{"steal_pct", 3.0}});
}

TEST_CASE("compare: the probe may not make a claim the raw ratio does not, and encode gets no verdict where the probe moved",
          "[compare][runs][state]") {
  const auto dir = bap::test::scratch_dir("compare-overcorrect");
  Rng rng(41);
  auto run = [&](const fs::path& d, double fast, double probe, double encode) {
    std::vector<FakeCell> cells = {cpu_cell("02_03", "mpeg4-fast", costs(rng, 30, 5000 * fast, 0.001))};
    cells.push_back({"02_03", "speed-probe", "probe_cpu_ns_per_pass", "ns", "thread-cputime", costs(rng, 30, 70000 * probe, 0.001)});
    cells.push_back({"02_03", "bai8", "encode_wall_ms", "ms", "steady_clock", costs(rng, 12, 14 * encode, 0.003)});
    for (auto& c : cells) c.state = kIdle;
    write_run(d, "c1", 2e9, {"02_03"}, {{"fps33", cells}});
  };
  run(dir / "a", 1, 1, 1);
  run(dir / "b", 0.99, 1.029, 1.0);  // the probe 2.9 % slower, mpeg4-fast unchanged: adjusted 0.962
  run(dir / "moved", 1.0, 1.10, 1.0);  // the machine 10 % slower by the probe
  {
    const Comparison c = compare_runs({dir / "a", dir / "b"});
    const CompareCell& x = cell_of(c, "02_03", "mpeg4-fast", "decode_cpu_ns_per_frame");
    REQUIRE(x.adjusted_ratio);
    CHECK(*x.adjusted_ratio < 0.97);
    CHECK(*x.adjusted_ci_high < 1 / 1.03);  // the adjusted interval alone would say `faster`
    CHECK(x.verdict == Verdict::unknown);
    CHECK_THAT(x.note, Catch::Contains("would rest on dividing by the speed probe"));
    CompareOptions never;
    never.adjust = ProbeAdjust::never;
    CHECK(cell_of(compare_runs({dir / "a", dir / "b"}, never), "02_03", "mpeg4-fast", "decode_cpu_ns_per_frame").verdict ==
          Verdict::same);
  }
  {
    const Comparison c = compare_runs({dir / "a", dir / "moved"});
    const CompareCell& e = cell_of(c, "02_03", "bai8", "encode_wall_ms");
    CHECK(e.verdict == Verdict::unknown);
    CHECK_THAT(e.note, Catch::Contains("no probe of their own kind"));
    // Where the probe stayed, the encode is judged on its raw ratio.
    CHECK(cell_of(compare_runs({dir / "a", dir / "a"}), "02_03", "bai8", "encode_wall_ms").verdict == Verdict::same);
  }
}

TEST_CASE("compare CLI: two stored tables runs whose recorded state differs come out unknown, with why",
          "[compare][cli][state]") {
  const auto dir = test::scratch_dir("compare-cli-state");
  const std::string bin = std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench ";
  REQUIRE(test::run_command(bin + "tables --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2 "
                                  "--no-frontier --no-closed-loop --codecs bai8,mpeg4 --out " +
                            (dir / "a").string() + " >/dev/null 2>&1")
              .code == 0);
  // The second run: the first, stored again with another machine state on every row (one more running
  // task, as a busy loop beside it adds), so the test does not hang on this machine's load.
  fs::copy(dir / "a", dir / "busy", fs::copy_options::recursive);
  {
    CsvTable t = read_csv(dir / "a" / "fps33" / "samples.csv");
    CsvTable out(t.header());
    for (std::size_t r = 0; r < t.rows().size(); ++r) {
      for (const auto& col : t.header()) {
        if (col == "running_tasks") out.cell(std::stod(t.at(r, col)) + 1.0);
        else if (col == "load_1min") out.cell(std::stod(t.at(r, col)) + 1.0);
        else out.cell(t.at(r, col));
      }
      out.end_row();
    }
    out.write(dir / "busy" / "fps33" / "samples.csv");
  }
  const test::ShellResult r = test::run_command(bin + "compare --json -o " + (dir / "cmp.csv").string() + " " +
                                                (dir / "a").string() + " " + (dir / "busy").string() + " 2>/dev/null");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["cells"].size() > 10);
  CHECK(j["state_sources"]["running_tasks"]["source"].get<std::string>().find("/proc/loadavg") != std::string::npos);
  std::size_t timed = 0;
  for (const auto& x : j["cells"]) {
    INFO(x["codec"] << " " << x["measure"] << ": " << x["note"]);
    if (x["codec"] == "speed-probe") {
      CHECK(x["verdict"] == "state");
      continue;
    }
    ++timed;
    CHECK(x["verdict"] == "unknown");
    CHECK(std::find(x["state_differs"].begin(), x["state_differs"].end(), "running_tasks") != x["state_differs"].end());
    CHECK_THAT(x["note"].get<std::string>(), Catch::Contains("running tasks") && Catch::Contains("in A,") &&
                                                 Catch::Contains("in B"));
    CHECK(x["state_b"]["running_tasks"].get<double>() == Approx(x["state_a"]["running_tasks"].get<double>() + 1));
  }
  CHECK(timed > 10);  // decodes, encodes and searches alike
  // The same run against itself: one state, nothing unknown for its sake.
  const auto self = nlohmann::json::parse(test::run_command(bin + "compare --json -o " + (dir / "self.csv").string() +
                                                            " " + (dir / "a").string() + " " + (dir / "a").string() +
                                                            " 2>/dev/null")
                                              .out);
  for (const auto& x : self["cells"]) CHECK(x["state_differs"].empty());
}

TEST_CASE("compare runs: the ARM generic timer's ticks are reference ticks like the TSC's, never core cycles",
          "[compare][runs]") {
  // An old-format table2 from an aarch64 run: its reference ticks go where the TSC's go.
  auto dir = test::scratch_dir("compare-generic-timer");
  Rng rng(6);
  write_run(dir / "new", "c1", 62.5e6, {"02_03"}, {{"fps33", {cpu_cell("02_03", "mpeg4", costs(rng, 9, 5000, 0.01))}}});
  write_run(dir / "old", "c0", 62.5e6, {"02_03"}, {{"fps33", {}}});
  fs::remove(dir / "old" / "fps33" / "samples.csv");
  std::ofstream(dir / "old" / "fps33" / "table2.csv")
      << "motion,clip,frames,bai8_nd,mpeg4_decode_cycles_per_frame,mpeg4_decode_cycles_source\n"
         "jog,02_03,48,12,300,measured:arm generic timer cntvct_el0 reference ticks at 62500000 Hz\n";
  Comparison c = compare_runs({dir / "old", dir / "new"});
  CHECK(any_note(c, "decode_tsc_ticks_per_frame"));  // only in the old run: named as left out
  CHECK_FALSE(any_note(c, "decode_cycles_per_frame"));
}
