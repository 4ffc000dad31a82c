// RAPL on a two-socket machine: the package figure is the sum over every package domain.
#include <catch2/catch.hpp>

#include <thread>

#include "energy/energy_interval.h"
#include "energy/rapl.h"
#include "energy/rapl_package.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

namespace {
struct Counter {
  std::filesystem::path file;
  std::uint64_t uj;
  void add(std::uint64_t delta) {
    uj += delta;
    test::write_text(file, std::to_string(uj));
  }
};
}  // namespace

TEST_CASE("RAPL package domains: names", "[rapl][package]") {
  CHECK(is_package_domain("package-0"));
  CHECK(is_package_domain("package-11"));
  CHECK_FALSE(is_package_domain("package-0:dram"));
  CHECK_FALSE(is_package_domain("package-"));
  CHECK_FALSE(is_package_domain("psys"));
  CHECK_FALSE(is_package_domain("cpu0:core"));
}

TEST_CASE("RAPL on two packages: both sockets summed, drams left out, per-domain values kept", "[rapl][package]") {
  auto root = test::energy_fixture_copy("powercap-2pkg", "energy-rapl-2pkg");
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);
  REQUIRE(open.reader->domains().size() == 4);
  CHECK(open.reader->domains()[0].name == "package-0");
  CHECK(open.reader->domains()[2].name == "package-1");
  Counter p0{test::powercap_zone(root, "intel-rapl:0") / "energy_uj", 1000000000};
  Counter p1{test::powercap_zone(root, "intel-rapl:1") / "energy_uj", 2000000000};
  Counter d0{test::powercap_zone(root, "intel-rapl:0:0") / "energy_uj", 300000000};

  EnergyIntervalOptions opt;
  opt.min_interval = std::chrono::milliseconds(20);
  opt.measure_idle = false;
  // Each call decodes 100 frames: 3000 µJ on the socket that runs it, 1000 µJ on the other, 700 µJ of DRAM.
  auto work = [&] {
    p0.add(3000);
    p1.add(1000);
    d0.add(700);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  };
  EnergyInterval e = measure_energy_interval(*open.reader, work, 100, opt);
  REQUIRE(e.repetitions >= 1);
  PackageEnergy pkg = package_energy(e);
  REQUIRE(pkg.per_frame.value);
  CHECK(*pkg.per_frame.value == Approx(40e-6));  // (3000 + 1000) µJ / 100 frames, dram not included
  CHECK(pkg.per_frame.provenance.kind == Provenance::Kind::measured);
  CHECK_THAT(pkg.per_frame.provenance.detail, Catch::Contains("sum of 2 packages") && Catch::Contains("intel-rapl:0") &&
                                                  Catch::Contains("intel-rapl:1") && Catch::Contains("gross"));
  REQUIRE(pkg.domains.size() == 2);
  CHECK(pkg.domains[0]["domain"] == "package-0");
  CHECK(pkg.domains[0]["gross_per_frame_J"].get<double>() == Approx(30e-6));
  CHECK(pkg.domains[1]["gross_per_frame_J"].get<double>() == Approx(10e-6));
  // Idle was not measured: the net figures say so instead of a zero.
  CHECK_THAT(pkg.domains[0]["net_J"].get<std::string>(), Catch::StartsWith("unavailable: "));
}

TEST_CASE("RAPL packages: net summed when every socket has it — one socket unreadable spoils the sum", "[rapl][package]") {
  EnergyInterval e;
  DomainEnergy a{"package-0", "rapl:powercap:intel-rapl:0 (package-0)", 2.0, 1.0, 1.5, 2e-6, 1.5e-6, ""};
  DomainEnergy b{"package-1", "rapl:powercap:intel-rapl:1 (package-1)", 1.0, 0.5, 0.25, 1e-6, 0.25e-6, ""};
  DomainEnergy dram{"package-0:dram", "rapl:powercap:intel-rapl:0:0 (dram)", 9.0, 0.1, 8.0, 9e-6, 8e-6, ""};
  e.domains = {a, dram, b};
  PackageEnergy sum = package_energy(e);
  REQUIRE(sum.per_frame.value);
  CHECK(*sum.per_frame.value == Approx(1.75e-6));
  CHECK_THAT(sum.per_frame.provenance.detail, Catch::Contains("net of idle"));

  e.domains = {a};
  CHECK(package_energy(e).per_frame.provenance.detail == "rapl:powercap:intel-rapl:0 (package-0) net of idle");

  DomainEnergy broken{"package-1", "rapl:powercap:intel-rapl:1 (package-1)", std::nullopt, std::nullopt, std::nullopt,
                      std::nullopt, std::nullopt, "counter read failed"};
  e.domains = {a, broken};
  PackageEnergy partial = package_energy(e);
  CHECK_FALSE(partial.per_frame.value);
  CHECK(partial.per_frame.provenance.kind == Provenance::Kind::unavailable);
  CHECK_THAT(partial.per_frame.provenance.detail, Catch::Contains("package-1: counter read failed"));

  e.domains = {dram};
  CHECK_THAT(package_energy(e).per_frame.provenance.detail, Catch::Contains("no package domain"));
}
