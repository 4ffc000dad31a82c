// The battery fuel gauge on fixture trees, and the window method against a simulated discharge.
#include <catch2/catch.hpp>
#include <pthread.h>

#include <atomic>
#include <cmath>
#include <ctime>
#include <fstream>
#include <thread>

#include "energy/battery.h"
#include "energy/energy_window.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;
namespace fs = std::filesystem;
using energy_impl::PolledValue;

TEST_CASE("battery: a laptop battery with energy_now is available while discharging", "[energy][battery]") {
  const BatteryScan s = scan_batteries(test::energy_fixture("battery-laptop") / "sys");
  REQUIRE(s.batteries.size() == 1);
  const Battery& b = s.batteries[0];
  CHECK(b.name == "BAT0");
  CHECK(b.available);
  REQUIRE(b.reading);
  CHECK(*b.reading == BatteryReading::energy_now);
  CHECK(b.id() == "battery:BAT0 energy_now (µWh)");
  auto v = read_battery(b);
  REQUIRE(v);
  CHECK(v->value == Approx(41230000 * 3.6e-3));  // µWh -> J
  CHECK(s.mains_online.empty());
}

TEST_CASE("battery: a phone's charge_counter is read with voltage_now", "[energy][battery]") {
  const BatteryScan s = scan_batteries(test::energy_fixture("phone") / "sys");
  REQUIRE(s.batteries.size() == 1);
  const Battery& b = s.batteries[0];
  CHECK(b.available);
  REQUIRE(b.reading);
  CHECK(*b.reading == BatteryReading::charge_counter);
  auto v = read_battery(b);
  REQUIRE(v);
  CHECK(v->value == Approx(2853000 * 3.6e-3));  // µAh -> C
  CHECK(v->aux == Approx(3.912));
}

TEST_CASE("battery: on AC, or charging, it is unavailable and says why", "[energy][battery]") {
  const BatteryScan s = scan_batteries(test::energy_fixture("battery-ac") / "sys");
  REQUIRE(s.batteries.size() == 1);
  CHECK_FALSE(s.batteries[0].available);
  CHECK(s.batteries[0].why.find("Charging") != std::string::npos);
  CHECK(s.batteries[0].why.find("AC") != std::string::npos);
  CHECK_FALSE(s.first_available());
  const BatteryScan none = scan_batteries(test::energy_fixture("hwmon-grace") / "sys");
  CHECK(none.batteries.empty());
  CHECK_FALSE(none.why_none.empty());
}

TEST_CASE("battery: steps are read off a series, and a reading that did not move gives no figure", "[energy][battery]") {
  std::vector<PolledValue> flat;
  for (int k = 0; k < 50; ++k) flat.push_back({static_cast<std::uint64_t>(k) * 10'000'000, 100.0, 0});
  StepAnalysis a = analyse_steps(flat, false);
  CHECK_FALSE(a.power_W);
  CHECK(a.why.find("moved 0 times") != std::string::npos);
  flat[30].value = flat.back().value = 99.0;  // one step only
  for (std::size_t k = 30; k < flat.size(); ++k) flat[k].value = 99.0;
  a = analyse_steps(flat, false);
  CHECK_FALSE(a.power_W);
  CHECK(a.why.find("moved 1 time") != std::string::npos);
  // 2 J steps every 0.1 s (polled every 10 ms): 20 W
  std::vector<PolledValue> s;
  for (int k = 0; k < 100; ++k) s.push_back({static_cast<std::uint64_t>(k) * 10'000'000, 1000.0 - 2.0 * (k / 10), 0});
  a = analyse_steps(s, false);
  REQUIRE(a.power_W);
  CHECK(*a.power_W == Approx(20.0));
  CHECK(a.step_J == Approx(2.0));
  CHECK(a.update_s == Approx(0.1));
  CHECK(a.changes == 9);
  // charge: 0.5 C steps at 4 V are 2 J steps
  for (auto& p : s) p.value /= 4.0, p.aux = 4.0;
  a = analyse_steps(s, true);
  REQUIRE(a.power_W);
  CHECK(*a.power_W == Approx(20.0));
  // rising: charging
  for (auto& p : s) p.value = -p.value;
  CHECK_FALSE(analyse_steps(s, false).power_W);
}

namespace {
// A fuel gauge driven by the CPU time of one thread: remaining energy falls at `idle_W` plus `joules_per_cpu_s`
// per CPU-second of that thread, rewritten (quantised to 1 µWh, atomically) every `update`.
class SimulatedGauge {
 public:
  SimulatedGauge(fs::path energy_now, clockid_t cpu_clock, double idle_W, double joules_per_cpu_s,
                 std::chrono::milliseconds update)
      : path_(std::move(energy_now)), clock_(cpu_clock), idle_W_(idle_W), per_cpu_(joules_per_cpu_s) {
    t0_ = std::chrono::steady_clock::now();
    cpu0_ = cpu_s();
    write();
    thread_ = std::thread([this, update] {
      while (!stop_) {
        std::this_thread::sleep_for(update);
        write();
      }
    });
  }
  ~SimulatedGauge() {
    stop_ = true;
    thread_.join();
  }

 private:
  double cpu_s() const {
    timespec ts{};
    ::clock_gettime(clock_, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
  }
  void write() {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double e_J = 150000.0 - idle_W_ * t - per_cpu_ * (cpu_s() - cpu0_);
    const fs::path tmp = path_.string() + ".tmp";
    {
      std::ofstream f(tmp, std::ios::trunc);
      f << static_cast<long long>(std::floor(e_J / 3.6e-3)) << "\n";
    }
    fs::rename(tmp, path_);
  }
  fs::path path_;
  clockid_t clock_;
  double idle_W_, per_cpu_;
  std::chrono::steady_clock::time_point t0_;
  double cpu0_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};
}  // namespace

TEST_CASE("battery: the window method recovers a simulated discharge within its bound", "[energy][battery]") {
  auto root = test::energy_fixture_copy("battery-laptop", "energy-battery-discharge");
  const fs::path energy_now = root / "sys/class/power_supply/BAT0/energy_now";
  clockid_t main_clock{};
  REQUIRE(::pthread_getcpuclockid(::pthread_self(), &main_clock) == 0);
  const double idle_W = 4.0, per_cpu = 10.0;
  SimulatedGauge gauge(energy_now, main_clock, idle_W, per_cpu, std::chrono::milliseconds(20));
  const BatteryScan s = scan_batteries(root / "sys");
  REQUIRE(s.first_available());
  const auto window = std::chrono::milliseconds(1200);
  BatteryMeter meter(*s.first_available(), battery_poll_period(window));
  // The work: spin about 2 ms of this thread's CPU per call, one "frame" per call; its CPU time is summed.
  double work_cpu = 0;
  std::uint64_t calls = 0;
  auto thread_cpu = [&] {
    timespec ts{};
    ::clock_gettime(main_clock, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
  };
  auto work = [&] {
    const double c0 = thread_cpu();
    volatile double x = 1;
    while (thread_cpu() - c0 < 0.002) x = x * 1.0000001;
    work_cpu += thread_cpu() - c0;
    ++calls;
  };
  WindowMeter* m = &meter;
  WindowOptions wo;
  wo.window = window;
  wo.pairs = 2;
  const auto results = measure_window_energy({m}, work, 1, wo);
  REQUIRE(results.size() == 1);
  const WindowEnergy& w = results[0];
  INFO(w.per_frame().provenance.detail);
  REQUIRE(w.net_per_frame_J);
  REQUIRE(w.uncertainty_per_frame_J);
  // What the gauge was told: per_cpu J per CPU-second of this thread, i.e. per frame per_cpu × its CPU time.
  const double expected = per_cpu * work_cpu / static_cast<double>(calls);
  CHECK(std::abs(*w.net_per_frame_J - expected) <= *w.uncertainty_per_frame_J);
  CHECK(*w.uncertainty_per_frame_J < 0.5 * expected);  // the bound is informative, not vacuous (a busy machine widens it)
  REQUIRE(w.idle_power_W);
  CHECK(*w.idle_power_W == Approx(idle_W).epsilon(0.15));
  CHECK(w.per_frame().provenance.available());
  CHECK(w.per_frame().provenance.detail.find("battery:BAT0 energy_now") != std::string::npos);
}

TEST_CASE("battery: a window whose reading does not move, or a gauge that starts charging, gives no figure",
          "[energy][battery]") {
  auto root = test::energy_fixture_copy("battery-laptop", "energy-battery-still");
  const BatteryScan s = scan_batteries(root / "sys");
  REQUIRE(s.first_available());
  BatteryMeter meter(*s.first_available(), std::chrono::milliseconds(5));
  meter.begin();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  const WindowReading still = meter.end();
  CHECK_FALSE(still.energy_J);
  CHECK(still.why.find("did not move") != std::string::npos);
  meter.begin();
  test::write_text(root / "sys/class/power_supply/BAT0/status", "Charging");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const WindowReading charging = meter.end();
  CHECK_FALSE(charging.energy_J);
  CHECK(charging.why.find("Charging") != std::string::npos);
  // A whole measurement from such windows is unavailable, with the reason, never a number.
  WindowMeter* m = &meter;
  WindowOptions wo;
  wo.window = std::chrono::milliseconds(30);
  wo.pairs = 1;
  const auto r = measure_window_energy({m}, [] {}, 1, wo);
  CHECK_FALSE(r[0].net_per_frame_J);
  CHECK_FALSE(r[0].per_frame().value);
  CHECK(r[0].per_frame().provenance.detail.find("no work/idle pair") != std::string::npos);
}
