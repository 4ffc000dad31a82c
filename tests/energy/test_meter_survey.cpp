// Machine facts and the `meters` probe.
#include <catch2/catch.hpp>

#include "energy/machine.h"
#include "energy/meter_survey.h"
#include "energy/run_counted.h"
#include "base/error.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

TEST_CASE("Machine facts from a fixture tree", "[machine]") {
  MachineInfo m = read_machine_info(test::energy_fixture("machine"));
  CHECK(m.vendor == "GenuineIntel");
  CHECK(m.is_intel());
  CHECK(m.model_name == "Intel(R) Core(TM) i5-6500 CPU @ 3.20GHz");
  CHECK(m.family == 6);
  CHECK(m.model == 94);
  CHECK(m.stepping == 3);
  CHECK(m.logical_cpus == 4);
  CHECK(m.physical_cores == 2);
  CHECK(m.cpuinfo_cache_bytes == 6144u * 1024);
  REQUIRE(m.caches.size() == 4);
  CHECK(m.caches[0].level == 1);
  CHECK(m.caches[0].type == "Data");
  CHECK(m.caches[0].size_bytes == 32u * 1024);
  CHECK(m.caches[3].level == 3);
  CHECK(m.caches[3].size_bytes == 8192u * 1024);
  CHECK(m.caches[3].shared_cpus == "0-3");
  CHECK(m.kernel == "Linux 5.15.0-91-generic #101-Ubuntu SMP Tue Nov 14 13:30:08 UTC 2023");
  CHECK(m.perf_event_paranoid == 1);
  CHECK_FALSE(m.hypervisor);
  CHECK(std::find(m.tsc_flags.begin(), m.tsc_flags.end(), "constant_tsc") != m.tsc_flags.end());

  auto j = m.to_json();
  CHECK(j["cpu"]["family"] == 6);
  CHECK(j["cpu"]["vendor"] == "GenuineIntel");
  CHECK(j["caches"].size() == 4);
  CHECK(j["perf_event_paranoid"] == 1);
}

TEST_CASE("Machine facts of this machine", "[machine]") {
  MachineInfo m = read_machine_info();
  CHECK(m.logical_cpus >= 1);
  CHECK_FALSE(m.vendor.empty());
  CHECK_THAT(m.kernel, Catch::StartsWith("Linux"));
  REQUIRE(m.perf_event_paranoid);
  CHECK(m.perf_event_paranoid == read_perf_event_paranoid());
  CHECK_THAT(describe_perf_event_paranoid(2), Catch::Contains("user-space"));
}

TEST_CASE("Missing machine files are noted, not invented", "[machine]") {
  MachineInfo m = read_machine_info(test::energy_fixture("powercap-empty"));
  CHECK(m.vendor.empty());
  CHECK_FALSE(m.family);
  CHECK_FALSE(m.perf_event_paranoid);
  CHECK(m.to_json()["cpu"]["family"].is_null());
  CHECK(m.notes.size() >= 3);
}

TEST_CASE("meters probe: every meter listed, RAPL from the fixture root", "[probe]") {
  MeterSurveyOptions o;
  o.root = test::energy_fixture("powercap-intel");
  MeterSurvey p = survey_meters(o);
  CHECK(p.rapl_selected == "powercap");
  std::map<std::string, MeterStatus> by;
  for (const auto& m : p.meters) by[m.meter] = m;
  for (const char* name : {"clock:steady_clock", "tsc", "perf:cycles", "perf:instructions", "perf:ref-cycles",
                           "perf:cache-misses", "perf:branch-misses", "perf:perf::TASK-CLOCK", "rapl:powercap",
                           "rapl:perf", "rapl:msr"})
    CHECK(by.count(name) == 1);
  CHECK(by["rapl:powercap"].available);
  CHECK_THAT(by["rapl:powercap"].detail, Catch::StartsWith("selected") && Catch::Contains("package-0"));
  CHECK_FALSE(by["rapl:perf"].available);
  CHECK(by["perf:perf::TASK-CLOCK"].available);
  for (const auto& m : p.meters)
    if (!m.available) CHECK_FALSE(m.detail.empty());
  auto j = p.to_json();
  CHECK(j["rapl_selected"] == "powercap");
  CHECK(j["meters"].size() == p.meters.size());
  CHECK(j["machine"]["perf_event_paranoid"] == 2);
  CHECK_THAT(p.to_text(), Catch::Contains("perf_event_paranoid = 2") && Catch::Contains("rapl:msr"));
}

TEST_CASE("measure: runs a command under counters", "[probe][measure]") {
  CountedRun ok = run_counted({"sh", "-c", "i=0; while [ $i -lt 3000 ]; do i=$((i+1)); done"},
                              {"perf::TASK-CLOCK", "cycles"});
  CHECK(ok.exit_code == 0);
  REQUIRE(ok.counts.size() == 2);
  REQUIRE(ok.counts[0].value);
  CHECK(*ok.counts[0].value > 0);
  CHECK(*ok.counts[0].value <= ok.wall_s * 1e9 * 1.05 + 1e6);
  if (!ok.events[1].opened) CHECK_FALSE(ok.counts[1].value);

  CountedRun fail = run_counted({"sh", "-c", "exit 3"}, {"perf::TASK-CLOCK"});
  CHECK(fail.exit_code == 3);
  CHECK_THROWS_AS(run_counted({"/no/such/program"}, {"perf::TASK-CLOCK"}), UsageError);
  CHECK_THROWS_AS(run_counted({}, {"perf::TASK-CLOCK"}), UsageError);
}

TEST_CASE("Machine frequency, SMT and load facts from a fixture tree — missing ones say why", "[machine]") {
  MachineInfo m = read_machine_info(test::energy_fixture("machine"));
  CHECK(m.governor.text == "powersave");
  CHECK(m.scaling_driver.text == "intel_pstate");
  CHECK(m.min_mhz.number == 800.0);
  CHECK(m.max_mhz.number == 3600.0);
  CHECK(m.current_mhz.number == Approx(3192.001));
  CHECK(m.hw_max_mhz.number == 3600.0);
  CHECK(m.cpuinfo_mhz.number == 3200.0);
  CHECK(m.boost.text == "on (intel_pstate/no_turbo = 0)");
  CHECK(m.smt_active.text == "1");
  CHECK(m.smt_control.text == "on");
  CHECK(m.sockets == 1);
  CHECK(m.threads_per_core.number == 2.0);
  CHECK(m.load_average.text == "0.52 0.41 0.30");
  CHECK(m.load_1min == 0.52);
  auto j = m.to_json();
  CHECK(j["frequency"]["max_mhz"] == 3600.0);
  CHECK(j["frequency"]["governor"] == "powersave");
  CHECK(j["cpu"]["smt_control"] == "on");

  MachineInfo none = read_machine_info(test::energy_fixture("powercap-empty"));
  auto k = none.to_json();
  for (const char* f : {"governor", "scaling_driver", "min_mhz", "max_mhz", "current_mhz", "boost", "cpuinfo_mhz"}) {
    INFO(f);
    REQUIRE(k["frequency"][f].is_string());
    CHECK_THAT(k["frequency"][f].get<std::string>(), Catch::StartsWith("unavailable: "));
  }
  CHECK_THAT(k["frequency"]["governor"].get<std::string>(), Catch::Contains("cpufreq absent"));
  CHECK_THAT(k["load_average"].get<std::string>(), Catch::Contains("loadavg absent"));
  CHECK_THAT(k["cpu"]["smt_active"].get<std::string>(), Catch::StartsWith("unavailable: "));
  CHECK_FALSE(none.load_1min);
  CHECK_THAT(libpfm_version(), Catch::Matches("[0-9]+\\.[0-9]+"));
}
