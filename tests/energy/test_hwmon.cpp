// hwmon energy counters and power sensors, on fixture trees.
#include <catch2/catch.hpp>

#include <atomic>
#include <thread>

#include "energy/energy_window.h"
#include "energy/hwmon.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;
namespace fs = std::filesystem;

TEST_CASE("hwmon: amd_energy's counters are found with labels, the socket is the total", "[energy][hwmon]") {
  const HwmonScan s = scan_hwmon(test::energy_fixture("hwmon-amd-energy") / "sys");
  REQUIRE(s.channels.size() == 3);
  CHECK(s.channels[0].chip == "amd_energy");
  CHECK(s.channels[0].label == "Ecore000");
  CHECK(s.channels[2].label == "Esocket0");
  CHECK(s.channels[2].kind == HwmonKind::energy);
  CHECK(*read_hwmon(s.channels[2]) == Approx(98765.4321));  // µJ -> J
  REQUIRE(s.skipped.size() == 1);
  CHECK(s.skipped[0].find("k10temp") != std::string::npos);
  const auto totals = hwmon_total_channels(s.channels);
  REQUIRE(totals.size() == 1);
  CHECK(totals[0].label == "Esocket0");
  CHECK(totals[0].id() == "hwmon:amd_energy@hwmon1:energy3_input (Esocket0)");
}

TEST_CASE("hwmon: Grace power meters, labelled from oem_info, the module rail is the total", "[energy][hwmon]") {
  const HwmonScan s = scan_hwmon(test::energy_fixture("hwmon-grace") / "sys");
  REQUIRE(s.channels.size() == 4);
  for (const auto& c : s.channels) {
    CHECK(c.kind == HwmonKind::power);
    CHECK(c.attribute == "power1_average");
    REQUIRE(c.interval_s);
    CHECK(*c.interval_s == Approx(0.05));
  }
  CHECK(*read_hwmon(s.channels[0]) == Approx(182.5));
  const auto totals = hwmon_total_channels(s.channels);
  REQUIRE(totals.size() == 1);
  CHECK(totals[0].label == "Module Power Socket 0");
}

TEST_CASE("hwmon: no hwmon folder, or a bad value, says why", "[energy][hwmon]") {
  const HwmonScan none = scan_hwmon(test::energy_fixture("battery-laptop") / "sys");
  CHECK(none.channels.empty());
  CHECK(none.why_none.find("absent") != std::string::npos);
  auto root = test::energy_fixture_copy("hwmon-amd-energy", "energy-hwmon-bad");
  test::write_text(root / "sys/class/hwmon/hwmon1/energy3_input", "12ab");
  const HwmonScan bad = scan_hwmon(root / "sys");
  CHECK(bad.channels.size() == 2);
  bool named = false;
  for (const auto& sk : bad.skipped) named |= sk.find("energy3_input") != std::string::npos && sk.find("not a whole number") != std::string::npos;
  CHECK(named);
}

TEST_CASE("hwmon: a counter is read before and after, and one that went backwards or stood still gives no figure", "[energy][hwmon]") {
  auto root = test::energy_fixture_copy("hwmon-amd-energy", "energy-hwmon-counter");
  const fs::path socket = root / "sys/class/hwmon/hwmon1/energy3_input";
  HwmonMeter meter(hwmon_total_channels(scan_hwmon(root / "sys").channels));
  meter.begin();
  test::write_text(socket, "98770432100");  // +5 J
  const WindowReading r = meter.end();
  REQUIRE(r.energy_J);
  CHECK(*r.energy_J == Approx(5.0));
  meter.begin();
  const WindowReading still = meter.end();
  CHECK_FALSE(still.energy_J);
  CHECK(still.why.find("did not move") != std::string::npos);
  meter.begin();
  test::write_text(socket, "1000");
  const WindowReading back = meter.end();
  CHECK_FALSE(back.energy_J);
  CHECK(back.why.find("backwards") != std::string::npos);
}

TEST_CASE("hwmon: a power sensor is sampled and integrated, within its bound", "[energy][hwmon]") {
  auto root = test::energy_fixture_copy("hwmon-grace", "energy-hwmon-power");
  const fs::path module = root / "sys/class/hwmon/hwmon1/power1_average";
  test::write_text(module, "100000000");  // 100 W
  HwmonMeter meter(hwmon_total_channels(scan_hwmon(root / "sys").channels), std::chrono::milliseconds(5));
  meter.begin();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  test::write_text(module, "200000000");  // 200 W for the second half
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  const WindowReading r = meter.end();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(r.energy_J);
  // 100 W for the first half, 200 W after: 45 J over 0.3 s (the actual span is a little longer)
  const double expected = 100 * 0.15 + 200 * (s - 0.15);
  INFO(r.detail << " bound " << r.uncertainty_J);
  CHECK(r.uncertainty_J > 0);
  CHECK(std::abs(*r.energy_J - expected) <= r.uncertainty_J);
  CHECK(r.detail.find("integrated") != std::string::npos);
}
