// perf_event counters through libpfm4.
#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>

#include "energy/clock.h"
#include "energy/counters.h"

using namespace bap;

namespace {
std::uint64_t busy(std::uint64_t iterations) {
  volatile std::uint64_t sink = 0;
  for (std::uint64_t i = 0; i < iterations; ++i) sink = sink + i * 2654435761u;
  return sink;
}
}  // namespace

TEST_CASE("Multiplex scaling is raw·enabled/running", "[counters]") {
  auto full = scale_multiplexed(1000, 500, 500);
  REQUIRE(full);
  CHECK(full->value == 1000);
  CHECK(full->running_fraction == 1.0);

  auto half = scale_multiplexed(1000, 800, 400);
  REQUIRE(half);
  CHECK(half->value == Approx(2000));
  CHECK(half->running_fraction == Approx(0.5));

  auto third = scale_multiplexed(300, 900, 300);
  REQUIRE(third);
  CHECK(third->value == Approx(900));
  CHECK(third->running_fraction == Approx(1.0 / 3));

  CHECK_FALSE(scale_multiplexed(1000, 800, 0));  // never scheduled: no estimate
  CHECK_FALSE(scale_multiplexed(0, 0, 0));
}

TEST_CASE("Group reads parse {nr, enabled, running, values}", "[counters]") {
  const std::uint64_t words[] = {3, 1000, 250, 11, 22, 33};
  auto r = parse_group_read(words, 3);
  REQUIRE(r);
  CHECK(r->time_enabled == 1000);
  CHECK(r->time_running == 250);
  CHECK(r->values == std::vector<std::uint64_t>{11, 22, 33});
  CHECK_FALSE(parse_group_read(words, 2));                          // nr disagrees
  CHECK_FALSE(parse_group_read(std::span(words).first(5), 3));      // truncated
  CHECK_FALSE(parse_group_read(std::span(words).first(2), 0));
}

TEST_CASE("perf_event_open errors are explained", "[counters]") {
  CounterOptions user;
  auto [d1, w1] = explain_perf_open_error(ENOENT, true, user, 2);
  CHECK(d1 == CounterDrop::not_supported);
  CHECK_THAT(w1, Catch::Contains("not supported by this PMU or VM"));

  CounterOptions kernel;
  kernel.count_kernel = true;
  auto [d2, w2] = explain_perf_open_error(EACCES, true, kernel, 2);
  CHECK(d2 == CounterDrop::denied);
  CHECK_THAT(w2, Catch::Contains("perf_event_paranoid is 2") && Catch::Contains("<= 1") &&
                     Catch::Contains("sysctl kernel.perf_event_paranoid"));

  CounterOptions cpu_wide;
  cpu_wide.pid = -1;
  CHECK_THAT(explain_perf_open_error(EPERM, true, cpu_wide, 1).second, Catch::Contains("<= 0"));
  CHECK_THAT(explain_perf_open_error(EACCES, true, user, std::nullopt).second, Catch::Contains("unreadable"));
  CHECK(explain_perf_open_error(EBUSY, true, user, 2).first == CounterDrop::no_resources);
  CHECK(explain_perf_open_error(EMFILE, false, user, 2).first == CounterDrop::no_resources);
  CHECK(explain_perf_open_error(EINVAL, true, user, 2).first == CounterDrop::not_supported);
  CHECK(explain_perf_open_error(EFAULT, true, user, 2).first == CounterDrop::other);
}

TEST_CASE("An unknown event is dropped on its own — the others stay", "[counters]") {
  CounterGroup g({"no-such-event-xyz", "perf::TASK-CLOCK"});
  REQUIRE(g.events().size() == 2);
  CHECK_FALSE(g.events()[0].opened);
  CHECK(g.events()[0].drop == CounterDrop::unknown_name);
  CHECK_THAT(g.events()[0].reason, Catch::Contains("unknown event name 'no-such-event-xyz'"));
  CHECK(g.events()[1].opened);
  g.start();
  busy(2'000'000);
  g.stop();
  auto ms = g.read();
  REQUIRE(ms.size() == 2);
  CHECK_FALSE(ms[0].value);
  CHECK(ms[0].provenance.kind == Provenance::Kind::unavailable);
  REQUIRE(ms[1].value);
  CHECK(*ms[1].value > 0);
}

TEST_CASE("cycles: not supported here, or a positive count on real hardware", "[counters][machine]") {
  CounterGroup g({"cycles", "instructions"});
  g.start();
  busy(5'000'000);
  g.stop();
  auto ms = g.read();
  REQUIRE(ms.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& ev = g.events()[i];
    INFO(ev.name << ": " << ev.reason);
    if (ev.opened) {
      // Real PMU: a busy loop of 5M iterations takes millions of cycles and instructions.
      REQUIRE(ms[i].value);
      CHECK(*ms[i].value > 1e6);
      CHECK(ms[i].provenance.kind == Provenance::Kind::measured);
      CHECK(ms[i].running_fraction > 0);
    } else {
      // No PMU (this VM) or not allowed: never a number, always a reason.
      CHECK_FALSE(ms[i].value);
      CHECK((ev.drop == CounterDrop::not_supported || ev.drop == CounterDrop::denied));
      CHECK_THAT(ms[i].provenance.detail, Catch::Contains("perf:" + ev.name) &&
                                              (Catch::Contains("not supported by this PMU or VM") ||
                                               Catch::Contains("perf_event_paranoid")));
    }
  }
  CHECK(g.events()[0].unit == "cycles");
  CHECK(g.events()[1].unit == "instructions");
}

TEST_CASE("perf::TASK-CLOCK measures a positive time for a busy loop", "[counters][machine]") {
  CounterGroup g({"perf::TASK-CLOCK"});
  REQUIRE(g.events()[0].opened);
  CHECK(g.events()[0].unit == "ns");
  CHECK_THAT(g.events()[0].encoding, Catch::Contains("TASK_CLOCK"));
  g.start();
  std::uint64_t t0 = steady_now_ns();
  busy(20'000'000);
  std::uint64_t wall = steady_now_ns() - t0;
  g.stop();
  auto v = g.value("perf::TASK-CLOCK");
  REQUIRE(v);
  CHECK(v->value > 0);
  // One thread cannot run longer than the wall time it spent (plus the ioctl edges).
  CHECK(v->value <= static_cast<double>(wall) * 1.05 + 1e6);
  auto m = g.read().at(0);
  CHECK(m.provenance.label() == "measured:perf:perf::TASK-CLOCK");
}

TEST_CASE("Each start/stop interval counts only itself", "[counters]") {
  CounterGroup g({"perf::TASK-CLOCK"});
  REQUIRE(g.opened_count() == 1);
  g.start();
  busy(40'000'000);
  g.stop();
  double long_ns = g.value(0)->value;
  g.start();
  busy(400'000);
  g.stop();
  double short_ns = g.value(0)->value;
  CHECK(short_ns > 0);
  CHECK(short_ns < long_ns);  // not cumulative: the counts and the enabled time restart
  CHECK(g.value(0)->running_fraction == Approx(1.0).margin(0.05));
}

TEST_CASE("Reading before stop() gives no number", "[counters]") {
  CounterGroup g({"perf::TASK-CLOCK"});
  auto ms = g.read();
  CHECK_FALSE(ms.at(0).value);
  CHECK_THAT(ms.at(0).provenance.detail, Catch::Contains("stop()"));
}

TEST_CASE("Default events are the ones meters probes", "[counters]") {
  const auto& d = default_counter_events();
  CHECK(std::find(d.begin(), d.end(), "cycles") != d.end());
  CHECK(std::find(d.begin(), d.end(), "perf::TASK-CLOCK") != d.end());
  CHECK(pfm_init_error().empty());
}
