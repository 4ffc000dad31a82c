// RAPL through powercap sysfs, on fixture trees.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include "base/error.h"
#include "energy/rapl.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;
using test::powercap_zone;
using test::write_text;

namespace {
std::optional<double> joules_of(const std::vector<Measurement>& ms, const std::string& name) {
  for (const auto& m : ms)
    if (m.name == name) return m.value;
  FAIL("no measurement " << name);
  return std::nullopt;
}
}  // namespace

TEST_CASE("powercap: domains, names and ranges from the fixture", "[rapl][powercap]") {
  auto open = open_powercap_reader(test::energy_fixture("powercap-intel"));
  REQUIRE(open.reader);
  const auto& d = open.reader->domains();
  REQUIRE(d.size() == 4);
  CHECK(d[0].name == "package-0");
  CHECK(d[0].id == "intel-rapl:0");
  CHECK(d[1].name == "package-0:core");
  CHECK(d[2].name == "package-0:uncore");
  CHECK(d[3].name == "psys");
  CHECK(d[0].wrap_modulus == 262143328850u);
  CHECK(d[0].joules_per_unit == 1e-6);
  CHECK(d[0].max_power_known);
  CHECK(d[0].max_power_w == Approx(95));
  CHECK_FALSE(d[1].max_power_known);
  CHECK(open.reader->source() == RaplSource::powercap);
  CHECK(open.reader->name() == "rapl:powercap");
}

TEST_CASE("powercap: a normal reading", "[rapl][powercap]") {
  auto root = test::energy_fixture_copy("powercap-intel", "energy-powercap-normal");
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);
  open.reader->start();
  write_text(powercap_zone(root, "intel-rapl:0") / "energy_uj", "12348678901");    // +3,000,000 µJ
  write_text(powercap_zone(root, "intel-rapl:0:0") / "energy_uj", "5002500000");   // +2,500,000 µJ
  write_text(powercap_zone(root, "intel-rapl:1") / "energy_uj", "900000000");      // unchanged
  open.reader->stop();
  auto ms = open.reader->read();
  CHECK(*joules_of(ms, "energy_package-0") == Approx(3.0));
  CHECK(*joules_of(ms, "energy_package-0:core") == Approx(2.5));
  CHECK(*joules_of(ms, "energy_psys") == 0.0);
  for (const auto& m : ms) {
    CHECK(m.unit == "J");
    CHECK(m.provenance.kind == Provenance::Kind::measured);
  }
  CHECK(ms[0].provenance.detail == "rapl:powercap:intel-rapl:0 (package-0)");
}

TEST_CASE("powercap: one wrap uses max_energy_range_uj", "[rapl][powercap]") {
  auto root = test::energy_fixture_copy("powercap-intel", "energy-powercap-wrap");
  write_text(powercap_zone(root, "intel-rapl:0") / "energy_uj", "262143000000");
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);
  auto a = open.reader->sample();
  write_text(powercap_zone(root, "intel-rapl:0") / "energy_uj", "1000000");
  auto b = open.reader->sample();
  std::vector<std::string> warnings;
  auto j = open.reader->joules_between(a, b, &warnings);
  // (262143328850 − 262143000000) + 1000000 = 1,328,850 µJ.
  CHECK(*j[0] == Approx(1.32885));
  CHECK(warnings.empty());
  CHECK(rapl_counter_delta(10, 4, 16) == 10);
  CHECK(rapl_counter_delta(4, 10, 16) == 6);
  CHECK(rapl_counter_delta(~0ull - 1, 3, 0) == 5);  // 64-bit counters wrap exactly
}

TEST_CASE("powercap: an interval long enough to wrap twice is warned about", "[rapl][powercap]") {
  RaplDomain d;
  d.name = "package-0";
  d.joules_per_unit = 1e-6;
  d.wrap_modulus = 262143328850u;  // 262,143 J
  d.max_power_w = 95;
  d.max_power_known = true;
  CHECK_FALSE(multiple_wrap_warning(d, 10.0));
  // 262143.3 J / 95 W = 2759.4 s
  CHECK_FALSE(multiple_wrap_warning(d, 2759.0));
  auto w = multiple_wrap_warning(d, 2760.0);
  REQUIRE(w);
  CHECK_THAT(*w, Catch::Contains("more than once") && Catch::Contains("package-0"));
  d.max_power_known = false;
  CHECK_THAT(*multiple_wrap_warning(d, 3000.0), Catch::Contains("assumed"));
}

TEST_CASE("powercap: a missing domain is skipped with the reason, the rest work", "[rapl][powercap]") {
  auto open = open_powercap_reader(test::energy_fixture("powercap-missing-domain"));
  REQUIRE(open.reader);
  REQUIRE(open.reader->domains().size() == 1);
  CHECK(open.reader->domains()[0].name == "package-0");
  REQUIRE(open.reader->skipped_domains().size() == 1);
  CHECK(open.reader->skipped_domains()[0].first == "package-0:dram");
  CHECK_THAT(open.reader->skipped_domains()[0].second, Catch::Contains("energy_uj missing"));
  open.reader->start();
  open.reader->stop();
  auto ms = open.reader->read();
  REQUIRE(ms.size() == 2);
  CHECK(ms[1].name == "energy_package-0:dram");
  CHECK_FALSE(ms[1].value);
  CHECK(ms[1].provenance.kind == Provenance::Kind::unavailable);
}

TEST_CASE("powercap: absent or empty trees say why", "[rapl][powercap]") {
  auto none = open_powercap_reader(test::energy_fixture("msr-intel"));
  CHECK_FALSE(none.reader);
  CHECK_THAT(none.why_not, Catch::Contains("sys/class/powercap absent"));
  auto empty = open_powercap_reader(test::energy_fixture("powercap-empty"));
  CHECK_FALSE(empty.reader);
  CHECK_THAT(empty.why_not, Catch::Contains("no intel-rapl:N zones"));
}

TEST_CASE("powercap: an unreadable energy_uj explains the PLATYPUS change", "[rapl][powercap]") {
  auto copy = test::energy_fixture_copy("powercap-intel", "energy-powercap-denied");
  // The unprivileged child must be able to walk to the fixture even when the checkout sits under a
  // private folder (e.g. mktemp -d), so the tree is moved to a world-traversable folder in /tmp.
  char tmpl[] = "/tmp/bapbench-rapl-XXXXXX";
  REQUIRE(::mkdtemp(tmpl) != nullptr);
  std::filesystem::path root = std::filesystem::path(tmpl) / "root";
  std::filesystem::permissions(tmpl, std::filesystem::perms::owner_all | std::filesystem::perms::group_exec |
                                         std::filesystem::perms::others_exec);
  std::filesystem::copy(copy, root, std::filesystem::copy_options::recursive);
  for (const char* z : {"intel-rapl:0", "intel-rapl:0:0", "intel-rapl:0:1", "intel-rapl:1"})
    std::filesystem::permissions(powercap_zone(root, z) / "energy_uj", std::filesystem::perms::owner_read);
  // Root reads anything, so the check runs as an unprivileged user in a child when we are root.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(fds[0]);
    if (::geteuid() == 0) {
      std::error_code ec;
      std::filesystem::permissions(root, std::filesystem::perms::all, std::filesystem::perm_options::add, ec);
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    }
    auto open = open_powercap_reader(root);
    std::string msg = open.reader ? std::string("OPENED") : open.why_not;
    [[maybe_unused]] auto n = ::write(fds[1], msg.data(), msg.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[512];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  std::filesystem::remove_all(tmpl);
  CHECK_THAT(msg, Catch::Contains("EACCES") && Catch::Contains("PLATYPUS") && Catch::Contains("CVE-2020-8694") &&
                      Catch::Contains("chmod a+r") && Catch::Contains("energy_uj"));
}

TEST_CASE("RAPL selection: powercap first, forcing a source, and reasons for none", "[rapl]") {
  RaplOptions o;
  o.root = test::energy_fixture("powercap-intel");
  auto sel = select_rapl(o);
  REQUIRE(sel.reader);
  CHECK(sel.reader->source() == RaplSource::powercap);
  REQUIRE(sel.tried.size() == 1);
  CHECK(sel.tried[0].available);

  o.force = RaplSource::msr;
  auto forced = select_rapl(o);
  CHECK_FALSE(forced.reader);
  REQUIRE(forced.tried.size() == 1);
  CHECK(forced.tried[0].source == RaplSource::msr);
  CHECK_THAT(forced.why_none(), Catch::Contains("msr:"));

  RaplOptions bare;
  bare.root = test::energy_fixture("msr-amd-old");
  auto none = select_rapl(bare);
  CHECK_FALSE(none.reader);
  REQUIRE(none.tried.size() == 3);
  CHECK_THAT(none.why_none(), Catch::Contains("powercap:") && Catch::Contains("perf:") &&
                                  Catch::Contains("family 0x15 has no RAPL MSRs"));
  CHECK(parse_rapl_source("perf") == RaplSource::perf);
  CHECK_THROWS_AS(parse_rapl_source("acpi"), UsageError);
}
