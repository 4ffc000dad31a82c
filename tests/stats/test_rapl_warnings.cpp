// Every RAPL interval warning reaches the provenance of the cells it affects and summary.md
// (powercap fixture tree; the "idle" is driven by the test).
#include <catch2/catch.hpp>

#include <fstream>
#include <thread>

#include "bench/runner/runner.h"
#include "energy/rapl_package.h"
#include "reports/summary.h"
#include "reports/tables.h"
#include "tests/test_data.h"

using namespace bap;

namespace {

std::filesystem::path fixture_copy(const std::string& scratch) {
  auto dst = test::scratch_dir(scratch);
  std::filesystem::copy(test::source_dir() / "tests" / "fixtures" / "energy" / "powercap-missing-domain", dst,
                        std::filesystem::copy_options::recursive);
  return dst;
}

void set_uj(const std::filesystem::path& f, std::uint64_t uj) {
  std::ofstream(f, std::ios::trunc) << uj << "\n";
}

}  // namespace

TEST_CASE("RAPL interval warnings reach the decode cells' provenance, table2 and summary.md", "[rapl][provenance]") {
  const auto root = fixture_copy("rapl-warnings");
  const auto energy = root / "sys" / "class" / "powercap" / "intel-rapl:0" / "energy_uj";
  std::uint64_t uj = 1000000;
  set_uj(energy, uj);

  bench::RunnerOptions o;
  o.counters = false;
  o.rapl = true;
  o.rapl_force = RaplSource::powercap;
  o.rapl_root = root;
  o.rapl_min_seconds = 5.0;       // far longer than the one repetition allowed:
  o.rapl_max_repetitions = 1;     // → "stopped at 1 repetitions before the ... minimum interval"
  o.rapl_idle = true;
  // The work costs nothing, the idle span draws 1 J: net energy is negative.
  o.rapl_idle_wait = [&](std::chrono::nanoseconds span) {
    std::this_thread::sleep_for(span);
    uj += 1000000;
    set_uj(energy, uj);
  };
  o.rep_seconds = 1e-12;
  o.warmup_max_reps = 2;
  o.min_reps = 3;
  o.min_seconds = 0;
  o.max_seconds = 0;
  bench::Runner runner(o);
  REQUIRE(runner.rapl_available());
  volatile int sink = 0;
  bench::OpMeasurement op = runner.run("fixture", [&] { sink = sink + 1; }, 10, 100);
  REQUIRE(op.energy);
  REQUIRE(op.energy->warnings.size() >= 2);
  const Measurement e = op.rapl_energy_per_frame_J();
  INFO(e.provenance.detail);
  CHECK(e.provenance.detail.find("is negative") != std::string::npos);
  CHECK(e.provenance.detail.find("stopped at 1 repetitions") != std::string::npos);
  for (const auto& w : op.energy->warnings) CHECK(e.provenance.detail.find(w) != std::string::npos);

  // The report side: a clip whose MPEG-4 decode carries these warnings.
  report::ClipStudy c;
  c.motion = "jog";
  c.clip = "02_03";
  report::StudyStream mpeg4, bai8;
  mpeg4.label = mpeg4.decode.codec = "mpeg4";
  mpeg4.table2 = mpeg4.budget = true;
  mpeg4.decode.energy_per_frame_J = e;
  mpeg4.decode.warnings = op.energy->warnings;
  bai8.label = bai8.decode.codec = "bai8";
  bai8.table2 = true;
  c.streams = {mpeg4, bai8};
  const report::CsvTable t2 = report::build_table2({c});
  const std::string& source = t2.at(0, "mpeg4_decode_energy_source");
  CHECK(source.find("is negative") != std::string::npos);
  CHECK(t2.at(0, "mpeg4_decode_energy_warnings").find("stopped at 1 repetitions") != std::string::npos);
  CHECK(t2.at(0, "bai8_decode_energy_warnings").empty());  // only the cells it affects
  report::SummaryRun run;
  run.folder = "fps33";
  run.title = "33 fps";
  run.clips = {c};
  const std::string md = report::summary_markdown({run}, {}, "test", "fixture", 0);
  CHECK(md.find("RAPL warnings") != std::string::npos);
  for (const auto& w : op.energy->warnings) CHECK(md.find("jog mpeg4 decode energy: " + w) != std::string::npos);
}

TEST_CASE("energy.json keeps each RAPL package domain of every decode cell", "[rapl][provenance]") {
  // Two sockets: the runner's decode draws 3000 µJ on one and 1000 µJ on the other per call of 100 frames.
  auto root = test::scratch_dir("rapl-domains-json");
  std::filesystem::copy(test::source_dir() / "tests" / "fixtures" / "energy" / "powercap-2pkg", root,
                        std::filesystem::copy_options::recursive);
  const auto zone = [&](const char* z) { return root / "sys" / "class" / "powercap" / z / "energy_uj"; };
  std::uint64_t p0 = 1000000000, p1 = 2000000000;
  set_uj(zone("intel-rapl:0"), p0);
  set_uj(zone("intel-rapl:1"), p1);
  bench::RunnerOptions o;
  o.counters = false;
  o.rapl_force = RaplSource::powercap;
  o.rapl_root = root;
  o.rapl_min_seconds = 0.01;
  o.rapl_idle = false;
  o.rep_seconds = 1e-12;
  o.warmup_max_reps = 2;
  o.min_reps = 3;
  o.min_seconds = 0;
  o.max_seconds = 0;
  bench::Runner runner(o);
  REQUIRE(runner.rapl_available());
  bench::OpMeasurement op = runner.run("fixture", [&] {
    set_uj(zone("intel-rapl:0"), p0 += 3000);
    set_uj(zone("intel-rapl:1"), p1 += 1000);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }, 100, 100);
  REQUIRE(op.energy);

  report::ClipStudy c;
  c.motion = "jog";
  c.clip = "02_03";
  report::StudyStream with_rapl, without;
  with_rapl.label = with_rapl.decode.codec = "bai8";
  with_rapl.decode.energy_per_frame_J = op.rapl_energy_per_frame_J();
  with_rapl.decode.energy_domains = package_energy(*op.energy).domains;
  without.label = without.decode.codec = "mpeg4";
  without.budget = true;
  with_rapl.table2 = without.table2 = true;
  without.decode.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J", "not measured");
  c.streams = {without, with_rapl};
  const auto dir = test::scratch_dir("rapl-domains-json-out");
  report::write_tables(dir, {c});
  std::ifstream in(dir / "energy.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json* cell = nullptr;
  for (const auto& x : j["cells"])
    if (x["codec"] == "bai8") cell = &x;
  REQUIRE(cell);
  CHECK((*cell)["clip"] == "02_03");
  REQUIRE((*cell)["domains"].size() == 2);
  CHECK((*cell)["domains"][0]["domain"] == "package-0");
  CHECK((*cell)["domains"][1]["domain"] == "package-1");
  const double d0 = (*cell)["domains"][0]["gross_per_frame_J"].get<double>();
  const double d1 = (*cell)["domains"][1]["gross_per_frame_J"].get<double>();
  CHECK(d0 == Approx(30e-6));
  CHECK(d1 == Approx(10e-6));
  CHECK((*cell)["energy_per_frame_J"].get<double>() == Approx(d0 + d1));  // the headline is their sum
  // A cell without RAPL says why instead of carrying a number.
  for (const auto& x : j["cells"])
    if (x["codec"] != "bai8") {
      CHECK(x["energy_per_frame_J"].is_null());
      CHECK(x["domains"].empty());
    }
}
