// Every RAPL interval warning reaches the provenance of the cells it affects and summary.md
// (powercap fixture tree; the "idle" is driven by the test).
#include <catch2/catch.hpp>

#include <fstream>
#include <thread>

#include "bench/runner/runner.h"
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
  c.mpeg4_decode.codec = "mpeg4";
  c.mpeg4_decode.energy_per_frame_J = e;
  c.mpeg4_decode.warnings = op.energy->warnings;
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
