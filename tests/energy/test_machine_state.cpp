// The machine-state readers (energy/machine_state.h) on fixture /proc and /sys trees, and on this machine.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>

#include "energy/machine_state.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

TEST_CASE("machine state: /proc/stat lines, with and without steal", "[machine_state]") {
  auto s = parse_proc_stat("cpu  10 2 3 40 5 0 1 7 0 0\ncpu0 5 1 1 20 2 0 1 4 0 0\ncpu1 5 1 2 20 3 0 0 3 0 0\n"
                           "procs_running 4\nprocs_blocked 0\n");
  REQUIRE(s);
  CHECK(s->all.steal == 7);
  CHECK(s->all.has_steal);
  CHECK(s->all.total() == 68);  // guest columns left out: user already holds them
  REQUIRE(s->cpus.size() == 2);
  CHECK(s->cpus.at(1).steal == 3);

  auto old = parse_proc_stat("cpu 1 2 3 4\n");
  REQUIRE(old);
  CHECK_FALSE(old->all.has_steal);
  CHECK_FALSE(parse_proc_stat("intr 1 2 3\nctxt 5\n"));
  CHECK_FALSE(parse_proc_stat("cpu 1 x 3 4 5\n"));
}

TEST_CASE("machine state: /proc/loadavg", "[machine_state]") {
  auto l = parse_loadavg("1.30 0.80 0.41 3/215 22085\n");
  REQUIRE(l);
  CHECK(l->one == Approx(1.30));
  CHECK(l->fifteen == Approx(0.41));
  CHECK(l->running == 3);
  CHECK(l->tasks == 215);
  CHECK_FALSE(parse_loadavg("1.30 0.80 0.41"));
  CHECK_FALSE(parse_loadavg("1.30 0.80 0.41 3-215 1"));
  CHECK_FALSE(parse_loadavg("-1 0.80 0.41 3/215 1"));
}

TEST_CASE("machine state: steal, load, running processes and frequency over an interval of fixture trees",
          "[machine_state]") {
  const StateSnapshot before = read_state(test::energy_fixture("state-before"), 1);
  const StateSnapshot after = read_state(test::energy_fixture("state-after"), 1);
  REQUIRE(before.stat);
  REQUIRE(after.load);
  const MachineState m = state_between(before, after);
  // Pinned to CPU 1: its own line, 20 steal ticks of 200.
  REQUIRE(m.steal_pct);
  CHECK(*m.steal_pct == Approx(10.0));
  CHECK(m.load_1min == Approx(1.30));
  CHECK(m.running_tasks == Approx(3));
  CHECK(m.cpu_mhz == Approx(2400));
  CHECK(m.why.empty());

  // Not pinned: every CPU's ticks, 25 of 400.
  const MachineState all = state_between(read_state(test::energy_fixture("state-before"), -1),
                                         read_state(test::energy_fixture("state-after"), -1));
  REQUIRE(all.steal_pct);
  CHECK(*all.steal_pct == Approx(6.25));
  CHECK_FALSE(all.cpu_mhz);  // cpu0 has no cpufreq in the fixture: unavailable, not a zero

  std::string why;
  CHECK(state_busy(after, m, 2, &why));
  CHECK_THAT(why, Catch::Contains("2.0 running processes besides this one") && Catch::Contains("steal 10.0 %"));
  CHECK_THAT(describe_state(after, m), Catch::Contains("load average 1.30 0.80 0.41") &&
                                           Catch::Contains("3.0 running processes") && Catch::Contains("steal 10.0 %"));
}

TEST_CASE("machine state: an idle interval is not busy, and no tick passed means no steal figure", "[machine_state]") {
  const StateSnapshot s = read_state(test::energy_fixture("state-before"), 1);
  const MachineState same = state_between(s, s);
  CHECK_FALSE(same.steal_pct);
  REQUIRE_FALSE(same.why.empty());
  CHECK_THAT(same.why.front(), Catch::Contains("no /proc/stat tick passed"));
  CHECK_FALSE(state_busy(s, same, 2));
}

TEST_CASE("machine state: missing files are named, nothing invented", "[machine_state]") {
  const StateSnapshot s = read_state(test::energy_fixture("powercap-empty"), 0);
  CHECK_FALSE(s.stat);
  CHECK_FALSE(s.load);
  CHECK_FALSE(s.cpu_khz);
  const MachineState m = state_between(s, s);
  CHECK_FALSE(m.steal_pct);
  CHECK_FALSE(m.load_1min);
  CHECK_FALSE(m.running_tasks);
  CHECK(m.why.size() == 3);
  CHECK_FALSE(read_running_tasks(test::energy_fixture("powercap-empty")));
  CHECK(read_running_tasks(test::energy_fixture("state-after")) == 3);
  const auto j = machine_state_json(s, m, nullptr);
  CHECK_THAT(j["signals"]["steal_pct"]["source"].get<std::string>(), Catch::StartsWith("unavailable:/proc/stat"));
  CHECK(j["at_start"]["steal_pct"].is_null());
}

TEST_CASE("machine state: this machine's readers and the timed thread's switches", "[machine_state]") {
  const StateSnapshot s = read_state();
  CHECK(s.stat);
  CHECK(s.load);
  auto t = thread_switches();
  REQUIRE(t);
  CHECK(t->voluntary >= 0);
  SchedulerEvents ev;
  if (ev.available()) {
    auto a = ev.read();
    REQUIRE(a);
    for (int i = 0; i < 20; ++i) ::usleep(200);  // each sleep is a voluntary context switch
    auto b = ev.read();
    REQUIRE(b);
    CHECK(b->context_switches - a->context_switches >= 20);
  } else {
    CHECK_THAT(ev.why(), Catch::Contains("perf_event_open"));
  }
}
