// The tables' internal consistency on a small real run (jog, 33 fps), and compare on two runs.
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>

#include "bench/runner/study.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "energy/profiles.h"
#include "reports/compare.h"
#include "reports/tables.h"
#include "test_data.h"

using namespace bap;
using report::CsvTable;

namespace {

bench::ClipSpec jog_spec() {
  bench::ClipSpec s;
  s.clip = "02_03";
  s.motion = "jog";
  s.file = bap::test::data_file("02_03.amc");
  s.asf = bap::test::data_file("02.asf");
  return s;
}

const report::ClipStudy& jog_study() {
  static const report::ClipStudy study = [] {
    bench::RunnerOptions ro;
    ro.min_reps = 3;
    ro.min_seconds = 0.01;
    ro.max_seconds = 0.05;
    bench::Runner runner(ro);
    bench::StudyOptions so;
    so.fps = 33;
    so.params.max_nd_values = 4;
    so.params.packed_bits = {6, 8};
    so.wnic = paper_wnic_profile();
    so.cpu = load_cpu_profile(find_energy_profile("cpu", "amd-epyc-9654-tdp"));
    so.bus = load_bus_profile(find_energy_profile("bus", "horowitz-2014-dram"));
    return bench::study_clip(jog_spec(), so, runner);
  }();
  return study;
}

Motion jog33() {
  return resample(read_motion(bap::test::data_file("02_03.amc")), 33);
}

double num(const CsvTable& t, const std::string& col, std::size_t row = 0) { return std::stod(t.at(row, col)); }

std::string bapbench() { return std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench"; }

int run(const std::string& cmd) {
  int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("table sizes equal the real files", "[tables]") {
  const auto& c = jog_study();
  CsvTable t1 = report::build_table1({c});
  CsvTable t2 = report::build_table2({c});
  Motion m = jog33();
  CHECK(num(t1, "frames") == m.frames());
  CHECK(num(t1, "raw_bytes") == 4.0 * m.frames() * m.dofs());
  CHECK(num(t1, "mpeg4_bytes") == find_codec("mpeg4").create({})->encode(m).bytes.size());
  bapindex::Params p;
  p.fdf = 0;
  p.nd = static_cast<int>(m.frames()) - 1;
  CHECK(num(t1, "bai_fdf0_bytes") == bapindex::encode(m, p).bytes.size());
  p.fdf = 6;
  CHECK(num(t1, "bai_fdf6_bytes") == bapindex::encode(m, p).bytes.size());
  bapindex::Params q;
  q.fdf = static_cast<int>(num(t2, "bai8_fdf"));
  q.nd = static_cast<int>(num(t2, "bai8_nd"));
  CHECK(num(t2, "bai8_bytes") == bapindex::encode(m, q).bytes.size());
  bapindex::Params k;
  k.fdf = static_cast<int>(num(t2, "bai_packed_fdf"));
  k.nd = static_cast<int>(num(t2, "bai_packed_nd"));
  k.bits = static_cast<int>(num(t2, "bai_packed_bits"));
  k.pack = true;
  CHECK(num(t2, "bai_packed_bytes") == bapindex::encode(m, k).bytes.size());
  CHECK(num(t2, "budget_bytes") == num(t2, "mpeg4_bytes"));
  if (t2.at(0, "bai8_feasible") == "true") CHECK(num(t2, "bai8_bytes") <= num(t2, "mpeg4_bytes"));
}

// Issue 12 item 2: a point is feasible when its real file fits in MPEG-4's real file, byte for byte.
TEST_CASE("every point marked feasible has file bytes <= MPEG-4 file bytes (jog and jump, 33 fps)", "[tables]") {
  bench::ClipSpec jump = jog_spec();
  jump.clip = "16_01";
  jump.motion = "jump";
  jump.file = bap::test::data_file("16_01.amc");
  jump.asf = bap::test::data_file("16.asf");
  bench::RunnerOptions ro;
  ro.min_reps = 1;
  ro.min_seconds = 0.001;
  bench::Runner runner(ro);
  bench::StudyOptions so;
  so.fps = 33;
  so.params.max_nd_values = 6;
  so.params.packed_bits = {6, 7, 8};
  so.params.closed_loop = false;
  so.wnic = paper_wnic_profile();
  so.cpu = load_cpu_profile(find_energy_profile("cpu", "amd-epyc-9654-tdp"));
  so.bus = load_bus_profile(find_energy_profile("bus", "horowitz-2014-dram"));
  const report::ClipStudy jump_study = bench::study_clip(jump, so, runner);
  for (const report::ClipStudy* c : {&jog_study(), &jump_study}) {
    INFO(c->motion);
    const Motion m = resample(read_motion(bap::test::data_file(c->source)), 33);
    const std::size_t mpeg4 = find_codec("mpeg4").create({})->encode(m).bytes.size();
    REQUIRE(c->find("mpeg4")->stream.bytes == mpeg4);
    REQUIRE(c->budget()->label == "mpeg4");
    REQUIRE(c->budget_bytes == mpeg4);
    for (const char* label : {"bai8", "bai_packed"})
      if (c->find(label)->feasible) CHECK(c->find(label)->stream.bytes <= mpeg4);
    CsvTable t2 = report::build_table2({*c});
    for (const char* p : {"bai8", "bai_packed"})
      if (t2.at(0, std::string(p) + "_feasible") == "true") CHECK(num(t2, std::string(p) + "_bytes") <= num(t2, "mpeg4_bytes"));
    // Grid cells (Fig. 6) near the budget: encode them for real; the model's file bytes are the real ones.
    const auto figures = report::build_figures(*c);
    const CsvTable& grid = figures.at("fig6_" + c->motion + ".csv");
    std::size_t near = 0;
    for (std::size_t r = 0; r < grid.rows().size(); ++r) {
      const auto file_bytes = static_cast<std::size_t>(num(grid, "file_bytes", r));
      if (file_bytes + 200 < mpeg4 || file_bytes > mpeg4 + 200) continue;
      bapindex::Params p;
      p.fdf = static_cast<int>(num(grid, "fdf", r));
      p.nd = static_cast<int>(num(grid, "nd", r));
      p.bits = static_cast<int>(num(grid, "bits", r));
      const std::size_t real = bapindex::encode(m, p).bytes.size();
      INFO("fdf " << p.fdf << " nd " << p.nd << " model file bytes " << file_bytes << " real " << real);
      CHECK(real == file_bytes);
      ++near;
    }
    CHECK(near > 0);
    // Fig. 5: a feasible point fits its budget; MPEG-4's own point is at its exact bytes.
    const CsvTable& curve = figures.at("fig5_" + c->motion + ".csv");
    bool mpeg4_point = false;
    for (std::size_t r = 0; r < curve.rows().size(); ++r) {
      if (curve.at(r, "feasible") == "true") CHECK(num(curve, "file_bytes", r) <= num(curve, "budget_bytes", r));
      if (curve.at(r, "mpeg4_point") == "true") {
        mpeg4_point = true;
        CHECK(num(curve, "budget_bytes", r) == mpeg4);
      }
    }
    CHECK(mpeg4_point);
  }
}

// Issue 14 (bounded-rans) and issue 24 §5 (bounded-pack): each error-bounded codec at the equal-size
// budget, its bound bisected to the largest file ≤ MPEG-4's bytes.
TEST_CASE("bounded-rans and bounded-pack rows: the file fits MPEG-4's bytes, a tighter bound's does not, the bound holds",
          "[tables]") {
  const auto& c = jog_study();
  const Motion m = jog33();
  CsvTable t2 = report::build_table2({c});
  struct Bound {  // the row's settings, read back from Table 2
    bool feasible;
    double bound_cm, tighter_cm;
    std::size_t tighter_bytes;
    int encodes;
    report::StreamFigures stream;
  };
  struct Row {
    std::string codec, prefix;
  };
  const std::size_t mpeg4_bytes = c.find("mpeg4")->stream.bytes;
  std::map<std::string, double> bound_of;
  for (const Row& r : {Row{"bounded-rans", "bounded_rans"}, Row{"bounded-pack", "bounded_pack"}}) {
    INFO(r.codec);
    const report::StudyStream& row = *c.find(r.codec);
    const Bound b{row.feasible, num(t2, r.prefix + "_max_error_bound_cm"), num(t2, r.prefix + "_tighter_bound_cm"),
                  static_cast<std::size_t>(num(t2, r.prefix + "_tighter_bound_bytes")),
                  static_cast<int>(num(t2, r.prefix + "_bisection_encode_calls")), row.stream};
    bound_of[r.codec] = b.bound_cm;
    REQUIRE(b.feasible);
    REQUIRE(b.encodes >= 2);
    auto bytes_at = [&](double bound) {
      return find_codec(r.codec).create({{"max-error", fmt::format("{}", bound)}})->encode(m).bytes.size();
    };
    // The row's file is the codec's real file at the chosen bound, and fits.
    CHECK(b.stream.codec == r.codec);
    CHECK(b.stream.bytes == bytes_at(b.bound_cm));
    CHECK(b.stream.bytes <= mpeg4_bytes);
    // Largest that fits at the crossing: the bisection's tighter end, within 0.1 % (or the 4-digit
    // neighbour), gives a file above MPEG-4's bytes. (Bytes are not monotone in the bound at the 1 %
    // scale, so a much tighter bound may fit again; the row reports this crossing.)
    REQUIRE(b.tighter_cm > 0);
    CHECK(b.tighter_cm < b.bound_cm);
    CHECK((b.bound_cm / b.tighter_cm <= 1.001 + 1e-12 ||
           std::stod(fmt::format("{:.4g}", std::sqrt(b.bound_cm * b.tighter_cm))) <= b.tighter_cm ||
           std::stod(fmt::format("{:.4g}", std::sqrt(b.bound_cm * b.tighter_cm))) >= b.bound_cm));
    CHECK(bytes_at(b.tighter_cm) == b.tighter_bytes);
    CHECK(b.tighter_bytes > mpeg4_bytes);
    // The guarantee, by the study's FK: measured max error ≤ the bound.
    CHECK(b.stream.max_error_cm <= b.bound_cm);
    CHECK(b.stream.max_error_cm > 0);
    CHECK(num(t2, r.prefix + "_bytes") == static_cast<double>(b.stream.bytes));
    CHECK(num(t2, r.prefix + "_max_error_cm") == Approx(b.stream.max_error_cm).margin(1e-6));  // 6 decimals
    CHECK(t2.at(0, r.prefix + "_feasible") == "true");
    CHECK(t2.at(0, r.prefix + "_params").find("max-error=") == 0);
    // Timed in the same group as the others, with the same columns.
    const report::DecodeCost& d = row.decode;
    REQUIRE(d.cost_per_frame.value);
    CHECK(d.codec == r.codec);
    CHECK(d.cost_meter == c.find("mpeg4")->decode.cost_meter);
    CHECK(num(t2, r.prefix + "_decode_reps") == static_cast<double>(d.reps));
    for (const char* over : {"mpeg4", "mpeg4_fast", "bai8"})
      CHECK(num(t2, r.prefix + "_over_" + over + "_decode_cost") ==
            Approx(num(t2, r.prefix + "_decode_cost_per_frame") / num(t2, std::string(over) + "_decode_cost_per_frame"))
                .epsilon(2e-3));
    CHECK(t2.at(0, r.prefix + "_bus_energy_source").find("no counting decoder") != std::string::npos);
  }
  // Two bisections, one per codec: bounded-pack's file is larger at an equal bound (docs/bounded-pack.md:
  // 1.09–2.41× over the frontier grid), so at equal bytes its bound is the looser (jog: 0.0048 vs 0.0017 cm).
  CHECK(bound_of.at("bounded-pack") > bound_of.at("bounded-rans"));
}

TEST_CASE("tables --codecs bounded-pack times bounded-pack's decode alone, and still reports both bounded rows",
          "[tables][cli]") {
  auto dir = bap::test::scratch_dir("tables-codecs-bounded-pack");
  REQUIRE(run(bapbench() + " tables --codecs bounded-pack --clips jog --no-native --no-closed-loop --no-frontier "
                           "--max-nd-values 2 --min-time 0 --min-reps 2 --meters none --progress never --out " +
              (dir / "o").string()) == 0);
  CsvTable smp = report::read_csv(dir / "o" / "fps33" / "samples.csv");
  std::set<std::string> decoded;
  for (std::size_t r = 0; r < smp.rows().size(); ++r)
    if (smp.at(r, "measure").rfind("decode_", 0) == 0) decoded.insert(smp.at(r, "codec"));
  CHECK(decoded == std::set<std::string>{"bounded-pack"});
  CsvTable t2 = report::read_csv(dir / "o" / "fps33" / "table2.csv");
  CHECK(num(t2, "bounded_pack_decode_reps") >= 2);
  CHECK(!t2.at(0, "bounded_pack_decode_cost_per_frame").empty());
  CHECK(num(t2, "bounded_rans_decode_reps") == 0);
  CHECK(t2.at(0, "bounded_rans_decode_cost_per_frame").empty());  // not selected: no figure, its source says why
  // The bisections run either way: both rows are there and fit.
  for (const char* p : {"bounded_rans", "bounded_pack"}) {
    INFO(p);
    CHECK(t2.at(0, std::string(p) + "_feasible") == "true");
    CHECK(num(t2, std::string(p) + "_bytes") <= num(t2, "budget_bytes"));
  }
}

TEST_CASE("ratio columns equal their quotients", "[tables]") {
  const auto& c = jog_study();
  CsvTable t1 = report::build_table1({c});
  CsvTable t2 = report::build_table2({c});
  for (const char* s : {"mpeg4", "bai_fdf0", "bai_fdf6"})
    CHECK(num(t1, std::string(s) + "_compression_ratio") ==
          Approx(num(t1, "raw_bytes") / num(t1, std::string(s) + "_bytes")).epsilon(1e-3));
  for (const char* bw : {"128kbps", "1Mbps", "4Mbps"})
    CHECK(num(t1, std::string("bai_fdf0_over_mpeg4_energy_") + bw) ==
          Approx(num(t1, std::string("bai_fdf0_energy_mJ_") + bw) / num(t1, std::string("mpeg4_energy_mJ_") + bw))
              .epsilon(1e-3));
  CHECK(num(t2, "f") == Approx(num(t2, "mpeg4_bytes") / num(t2, "raw_bytes")).epsilon(1e-5));
  REQUIRE(!t2.at(0, "bai8_over_mpeg4_decode_cost").empty());  // one meter for both
  CHECK(num(t2, "bai8_over_mpeg4_decode_cost") ==
        Approx(num(t2, "bai8_decode_cost_per_frame") / num(t2, "mpeg4_decode_cost_per_frame")).epsilon(2e-3));
  CHECK(num(t2, "bai8_over_mpeg4_fast_decode_cost") ==
        Approx(num(t2, "bai8_decode_cost_per_frame") / num(t2, "mpeg4_fast_decode_cost_per_frame")).epsilon(2e-3));
}

TEST_CASE("WNIC energies equal eq. 10 recomputed", "[tables]") {
  CsvTable t1 = report::build_table1({jog_study()});
  const double duration = num(t1, "duration_s");
  const std::pair<const char*, double> links[] = {{"128kbps", 128e3}, {"1Mbps", 1e6}, {"4Mbps", 4e6}};
  for (const char* s : {"mpeg4", "bai_fdf0", "bai_fdf6"})
    for (const auto& [label, B] : links) {
      const double bits = 8 * num(t1, std::string(s) + "_bytes");
      const double rx = bits / B;  // S/B
      // eq. 10: E = E_R·S/B + E_S·(T − S/B), E_R = 1425 mJ/s, E_S = 177 mJ/s
      const double expected = 1425 * rx + 177 * std::max(0.0, duration - rx);
      INFO(s << " " << label);
      CHECK(num(t1, std::string(s) + "_energy_mJ_" + label) == Approx(expected).epsilon(2e-3));
    }
  CHECK(t1.at(0, "energy_source").find("modeled:") == 0);
}

TEST_CASE("every cost column has a source, and no figure stands where its meter is unavailable", "[tables]") {
  const auto& c = jog_study();
  for (const CsvTable& t : {report::build_table2({c}), report::build_table1({c})}) {
    for (std::size_t i = 0; i < t.header().size(); ++i) {
      const std::string& h = t.header()[i];
      const auto pos = h.rfind("_source");
      if (pos == std::string::npos || pos + 7 != h.size()) continue;
      const std::string source = t.rows()[0][i];
      INFO(h << " = " << source);
      CHECK(!source.empty());
      const bool unavailable = source.rfind("unavailable:", 0) == 0;
      CHECK((unavailable || source.rfind("measured:", 0) == 0 || source.rfind("modeled:", 0) == 0));
      if (h == "energy_source") continue;
      // the value column is the one just before its source
      const std::string value = t.rows()[0][i - 1];
      CHECK(unavailable == value.empty());
    }
  }
  // Cycles are perf cycles or nothing; without them the headline cost is CPU time in ns, named so.
  const report::DecodeCost& mpeg4_decode = c.find("mpeg4")->decode;
  const auto& cyc = mpeg4_decode.cycles_per_frame;
  if (cyc.value) {
    CHECK(cyc.provenance.detail == "perf:cycles");
    CHECK(mpeg4_decode.cost_meter == "perf:cycles");
  } else {
    CHECK((mpeg4_decode.cost_meter == "task-clock" || mpeg4_decode.cost_meter == "thread-cputime"));
    CHECK(mpeg4_decode.cost_unit == "ns");
  }
  CHECK(mpeg4_decode.tsc_per_frame.provenance.detail.find("not core cycles") != std::string::npos);
  const auto& ins = mpeg4_decode.instructions_per_frame;
  if (!ins.value) CHECK(!ins.provenance.detail.empty());
}

TEST_CASE("tables CLI writes every file, refuses another commit's folder, and compare matches two runs", "[tables][cli]") {
  auto dir = bap::test::scratch_dir("tables-cli");
  const std::string base = bapbench() + " tables --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2";
  REQUIRE(run(base + " --out " + (dir / "a").string()) == 0);
  for (const char* f : {"machine.json", "summary.md", "fps33/table1.csv", "fps33/table2.csv", "fps33/table3.csv",
                        "fps33/fig4_jog.csv", "fps33/fig5_jog.csv", "fps33/fig6_jog.csv"})
    CHECK(std::filesystem::exists(dir / "a" / f));
  {
    // samples.csv: one row per timed repetition; table2's counts and medians agree with it.
    CsvTable smp = report::read_csv(dir / "a" / "fps33" / "samples.csv");
    CHECK(smp.header() == std::vector<std::string>{"clip", "codec", "measure", "unit", "meter", "rep", "round", "value",
                                                   "steal_pct", "load_1min", "running_tasks", "cpu_mhz",
                                                   "involuntary_switches", "context_switches", "cpu_migrations"});
    // Every timed row carries the machine's state over its interval: the thread's switches (whole counts)
    // and the load average on every row, decodes, encodes and searches alike.
    for (std::size_t r = 0; r < smp.rows().size(); ++r) {
      INFO(smp.at(r, "codec") << " " << smp.at(r, "measure") << " rep " << smp.at(r, "rep"));
      const std::string invol = smp.at(r, "involuntary_switches");
      REQUIRE(!invol.empty());
      CHECK(std::stod(invol) == std::floor(std::stod(invol)));
      REQUIRE(!smp.at(r, "load_1min").empty());
      CHECK(std::stod(smp.at(r, "load_1min")) >= 0);
      REQUIRE(!smp.at(r, "running_tasks").empty());
      CHECK(std::stod(smp.at(r, "running_tasks")) >= 1);  // this thread, at least
    }
    // Decodes, their speed probe and the encodes are timed in 3 rounds (--decode-rounds), each labelled.
    for (const std::string codec : {"mpeg4", "bai8", "bounded-rans", "bounded-pack", "speed-probe"}) {
      std::set<std::string> rounds;
      const std::string measure = codec == "speed-probe" ? "probe_cpu_ns_per_pass" : "decode_cpu_ns_per_frame";
      for (std::size_t r = 0; r < smp.rows().size(); ++r)
        if (smp.at(r, "codec") == codec && smp.at(r, "measure") == measure) rounds.insert(smp.at(r, "round"));
      INFO(codec);
      CHECK(rounds == std::set<std::string>{"1", "2", "3"});
    }
    CsvTable t2a = report::read_csv(dir / "a" / "fps33" / "table2.csv");
    for (const auto& [codec, prefix] : std::vector<std::pair<std::string, std::string>>{
             {"mpeg4", "mpeg4"}, {"mpeg4-fast", "mpeg4_fast"}, {"bai8", "bai8"}, {"bai_packed", "bai_packed"},
             {"bounded-rans", "bounded_rans"}, {"bounded-pack", "bounded_pack"}}) {
      std::vector<double> v;
      for (std::size_t r = 0; r < smp.rows().size(); ++r)
        if (smp.at(r, "codec") == codec && smp.at(r, "measure") == "decode_cpu_ns_per_frame") v.push_back(std::stod(smp.at(r, "value")));
      INFO(codec);
      REQUIRE(!v.empty());
      CHECK(static_cast<double>(v.size()) == num(t2a, prefix + "_decode_cpu_ns_per_frame_n"));
      std::sort(v.begin(), v.end());
      const double med = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
      CHECK(num(t2a, prefix + "_decode_cpu_ns_per_frame_median") == Approx(med).epsilon(1e-3));
      CHECK(num(t2a, prefix + "_decode_cpu_ns_per_frame_min") == Approx(v.front()).epsilon(1e-3));
    }
  }
  REQUIRE(run(base + " --out " + (dir / "b").string()) == 0);
  report::Comparison cmp = report::compare_runs({dir / "a", dir / "b"});
  REQUIRE_FALSE(cmp.cells.empty());
  for (const auto& c : cmp.cells) {
    CHECK(c.clip == "02_03");
    CHECK(c.ratio);  // every cell both runs hold gets a ratio
    CHECK(c.n_a > 0);  // from samples.csv
    if (c.measure == "decode_cpu_ns_per_frame") {
      // one machine: judged on the probe-adjusted ratio, its interval widened by the 3 rounds
      CHECK(c.basis == "adjusted");
      CHECK(c.probe_ratio);
      CHECK(c.rounds_a == 3);
      CHECK(c.rounds_b == 3);
    }
  }
  REQUIRE(run(bapbench() + " compare " + (dir / "a").string() + " " + (dir / "b").string() + " -o " +
              (dir / "cmp.csv").string()) == 0);
  CHECK(std::filesystem::exists(dir / "cmp.csv"));

  // Different QCPs compare, with a note on the cells they touch.
  std::filesystem::copy(dir / "b", dir / "c", std::filesystem::copy_options::recursive);
  CsvTable t2 = report::read_csv(dir / "c" / "fps33" / "table2.csv");
  std::string text = read_text_file(dir / "c" / "fps33" / "table2.csv", 1 << 20);
  const std::size_t col = t2.column("bai8_settings");
  // rewrite the data row with another nd
  auto rows = t2.rows();
  rows[0][col] += "1";
  CsvTable edited(t2.header());
  for (auto& r : rows) {
    for (auto& cell : r) edited.cell(cell);
    edited.end_row();
  }
  edited.write(dir / "c" / "fps33" / "table2.csv");
  report::Comparison qcp = report::compare_runs({dir / "a", dir / "c"});
  bool noted = false;
  for (const auto& c : qcp.cells)
    if (c.codec == "bai8") noted = noted || c.note.find("different QCPs: bai8_settings") != std::string::npos;
  CHECK(noted);
  CHECK(run(bapbench() + " compare --markdown " + (dir / "a").string() + " " + (dir / "c").string() + " -o " +
            (dir / "cmp2.csv").string()) == 0);

  // Another commit's results are not overwritten without --force.
  std::string mj = read_text_file(dir / "a" / "machine.json", 1 << 20);
  const auto at = mj.find("\"git_commit\": \"");
  REQUIRE(at != std::string::npos);
  mj.insert(at + 15, "0000000-other-");
  write_file_atomic(dir / "a" / "machine.json", mj);
  const std::string before = read_text_file(dir / "a" / "fps33" / "table1.csv", 1 << 20);
  CHECK(run(base + " --out " + (dir / "a").string()) == 2);
  CHECK(read_text_file(dir / "a" / "fps33" / "table1.csv", 1 << 20) == before);
  CHECK(run(base + " --force --out " + (dir / "a").string()) == 0);
}

TEST_CASE("a tables run killed mid-way leaves the previous results intact", "[tables][kill]") {
  auto dir = bap::test::scratch_dir("tables-kill");
  const std::string base = bapbench() + " tables --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2 --out " +
                           (dir / "r").string();
  REQUIRE(run(base) == 0);
  const auto t1 = dir / "r" / "fps33" / "table1.csv";
  const auto t2 = dir / "r" / "fps33" / "table2.csv";
  const std::string old2 = read_text_file(t2, 1 << 20);
  const std::string old_machine = read_text_file(dir / "r" / "machine.json", 1 << 20);
  // The hook SIGKILLs the process after writing table2.csv's temporary file, before its rename.
  const int rc = std::system(("BAPBENCH_TEST_FAIL_BEFORE_RENAME=table2.csv " + base + " >/dev/null 2>&1").c_str());
  const bool killed = WIFSIGNALED(rc) || (WIFEXITED(rc) && WEXITSTATUS(rc) == 128 + SIGKILL);
  CHECK(killed);
  CHECK(read_text_file(t2, 1 << 20) == old2);                                    // not clobbered
  CHECK(read_text_file(dir / "r" / "machine.json", 1 << 20) == old_machine);     // still the old, complete run
  CHECK(report::read_csv(t1).rows().size() == 1);                                // table1 complete (old or new)
}

TEST_CASE("the next run removes the temporaries a killed run left", "[tables][kill]") {
  auto dir = bap::test::scratch_dir("tables-stale");
  write_file_atomic(dir / "keep.csv", std::string_view("x\n"));
  // pid 2^22 + 7 is above the default pid_max, so no process has it
  write_file_atomic(dir / "table2.csv.tmp.4194311.0", std::string_view("half"));
  CHECK(remove_stale_temporaries(dir) == 1);
  CHECK(std::filesystem::exists(dir / "keep.csv"));
  CHECK(!std::filesystem::exists(dir / "table2.csv.tmp.4194311.0"));
}

TEST_CASE("compare refuses a machine.json of the wrong shape as bad input", "[tables][compare]") {
  auto dir = bap::test::scratch_dir("compare-shape");
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  write_file_atomic(dir / "a" / "machine.json", std::string_view("{\"machine\": 3}"));
  write_file_atomic(dir / "b" / "machine.json", std::string_view("[1, 2]"));
  CHECK_THROWS_AS(report::compare_runs({dir / "a", dir / "b"}), InputError);
  CHECK(run(bapbench() + " compare " + (dir / "a").string() + " " + (dir / "b").string() + " -o " +
            (dir / "c.csv").string()) == 3);
}
