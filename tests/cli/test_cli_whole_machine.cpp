// `meters`, `tables` and `frontier` with --sysfs-root: hwmon and battery fixture trees stand in for a
// machine, and a simulated discharge checks the battery window method end to end.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <thread>

#include "base/atomic_file.h"
#include "reports/csv.h"
#include "test_data.h"
#include "tests/cli/cli_run.h"

extern char** environ;

using namespace bap;
namespace fs = std::filesystem;

namespace {

using Result = bap::test::CliResult;
Result run(const std::string& args) { return bap::test::run_bapbench(args, bap::test::Stderr::merged); }

fs::path fixture(const std::string& name) { return bap::test::source_dir() / "tests" / "fixtures" / "energy" / name; }

fs::path copy_fixture(const std::string& name, const std::string& scratch) {
  auto dst = bap::test::scratch_dir(scratch);
  fs::copy(fixture(name), dst, fs::copy_options::recursive);
  return dst;
}

// The line of `meters` output for one meter.
std::string line_of(const std::string& out, const std::string& meter) {
  std::size_t at = 0;
  while ((at = out.find(meter, at)) != std::string::npos) {
    if (at == 0 || out[at - 1] == '\n') return out.substr(at, out.find('\n', at) - at);
    ++at;
  }
  return "";
}

}  // namespace

TEST_CASE("meters --sysfs-root: a hand-made tree's hwmon and battery meters are listed, with units", "[cli][meters]") {
  // One tree with a laptop battery and an amd_energy chip.
  auto dir = bap::test::scratch_dir("cli-meters-sysfs");
  fs::copy(fixture("battery-laptop") / "sys", dir / "sys", fs::copy_options::recursive);
  fs::copy(fixture("hwmon-amd-energy") / "sys", dir / "sys", fs::copy_options::recursive | fs::copy_options::skip_existing);
  Result r = run("meters --sysfs-root " + (dir / "sys").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::string bat = line_of(r.out, "battery:BAT0");
  CHECK(bat.find("available") != std::string::npos);
  CHECK(bat.find("UNAVAILABLE") == std::string::npos);
  CHECK(bat.find("µWh") != std::string::npos);
  const std::string socket = line_of(r.out, "hwmon:amd_energy@hwmon1:energy3_input");
  CHECK(socket.find("available") != std::string::npos);
  CHECK(socket.find("µJ") != std::string::npos);
  CHECK(r.out.find("hwmon:     hwmon:amd_energy@hwmon1:energy3_input (Esocket0)") != std::string::npos);

  Result ac = run("meters --sysfs-root " + (fixture("battery-ac") / "sys").string());
  INFO(ac.out);
  REQUIRE(ac.code == 0);
  const std::string charging = line_of(ac.out, "battery:BAT0");
  CHECK(charging.find("UNAVAILABLE") != std::string::npos);
  CHECK(charging.find("status is Charging") != std::string::npos);

  Result grace = run("meters --json --sysfs-root " + (fixture("hwmon-grace") / "sys").string());
  REQUIRE(grace.code == 0);
  const auto j = nlohmann::json::parse(grace.out);
  int power = 0;
  for (const auto& m : j["meters"])
    if (m["kind"] == "hwmon" && m["available"] == true) {
      ++power;
      CHECK(m["detail"].get<std::string>().find("µW (sampled and integrated)") != std::string::npos);
    }
  CHECK(power == 4);
  CHECK(j["hwmon"].get<std::string>().find("Module Power Socket 0") != std::string::npos);

  CHECK(run("meters --sysfs-root " + (dir / "nonexistent").string()).code == 4);  // a missing input folder: I/O
}

TEST_CASE("meters --root: an ARM machine's MIDR names the CPU, its PMU says why its events are missing",
          "[cli][meters][arm]") {
  Result r = run("meters --json --root " + fixture("arm-neoverse-n1").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["machine"]["cpu"]["model_name"] == "ARM Neoverse N1");
  CHECK(j["machine"]["cpu"]["midr"]["code"] == "0x41/0xd0c r3p1 x4");
  bool pmu = false, cycles = false;
  for (const auto& m : j["meters"]) {
    if (m["meter"] == "pmu:arm_n1") {
      pmu = true;
      CHECK_FALSE(m["detail"].get<std::string>().empty());
    }
    if (m["meter"] == "perf:arm_n1::CPU_CYCLES") cycles = true;
  }
  CHECK(pmu);
  CHECK(cycles);
}

TEST_CASE("tables --meters: hwmon and battery are accepted, anything else is a usage error", "[cli][tables]") {
  auto dir = bap::test::scratch_dir("cli-tables-meters-bad");
  Result r = run("tables --meters perf,joulemeter --out " + (dir / "o").string());
  CHECK(r.code == 2);
  CHECK(r.out.find("hwmon, battery") != std::string::npos);
  CHECK(run("tables --energy-window 0 --out " + (dir / "o").string()).code == 2);
}

namespace {
// Table 2's bai8 decode CPU time per frame (the timed repetitions' median), if measured.
std::optional<double> bai8_cpu_ns_per_frame(const fs::path& table2) {
  const report::CsvTable t = report::read_csv(table2);
  if (t.rows().empty()) return std::nullopt;
  const std::string& v = t.rows().front().at(t.column("bai8_decode_cpu_ns_per_frame"));
  if (v.empty()) return std::nullopt;
  return std::stod(v);
}

// The bapbench process's CPU time, via its CPU-time clock.
double process_cpu_s(clockid_t clock) {
  timespec ts{};
  if (::clock_gettime(clock, &ts) != 0) return std::nan("");
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
}  // namespace

TEST_CASE("tables --meters battery: a simulated discharge is measured within the reported uncertainty",
          "[cli][tables][battery]") {
  // The helper plays the fuel gauge: energy_now falls at idle_W plus joules_per_cpu_s for every CPU-second of
  // the bapbench process, rewritten every 20 ms in whole µWh. The measured energy per frame must agree with
  // what it put in: joules_per_cpu_s × the process's CPU seconds per frame over the same windows.
  const double idle_W = 3.0, joules_per_cpu_s = 12.0;
  auto root = copy_fixture("battery-laptop", "cli-tables-discharge");
  const fs::path energy_now = root / "sys/class/power_supply/BAT0/energy_now";
  const fs::path out = root / "out";
  std::vector<std::string> args = {std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench", "tables", "--codecs", "bai8",
                                   "--clips", "jog", "--no-native", "--no-closed-loop", "--no-frontier",
                                   "--max-nd-values", "2", "--min-time", "0", "--min-reps", "2", "--meters",
                                   "perf,battery", "--sysfs-root", (root / "sys").string(), "--energy-window", "1.2",
                                   "--progress", "never", "--out", out.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  REQUIRE(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) == 0);
  clockid_t clock{};
  REQUIRE(::clock_getcpuclockid(pid, &clock) == 0);
  std::atomic<bool> done{false};
  std::thread gauge([&] {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = process_cpu_s(clock);
    while (!done) {
      const double cpu = process_cpu_s(clock);
      if (std::isnan(cpu)) break;  // the process ended
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double e_J = 148428.0 - idle_W * t - joules_per_cpu_s * (cpu - cpu0);
      const fs::path tmp = energy_now.string() + ".tmp";
      {
        std::ofstream f(tmp, std::ios::trunc);
        f << static_cast<long long>(std::floor(e_J / 3.6e-3)) << "\n";
      }
      fs::rename(tmp, energy_now);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  int status = 0;
  ::waitpid(pid, &status, 0);
  done = true;
  gauge.join();
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);

  const auto ej = nlohmann::json::parse(read_text_file(out / "fps33" / "energy.json", 1 << 24));
  const nlohmann::json* bai8 = nullptr;
  for (const auto& c : ej["cells"])
    if (c["codec"] == "bai8") bai8 = &c;
  REQUIRE(bai8);
  const auto& b = (*bai8)["whole_machine"]["battery"];
  INFO(b.dump(1));
  REQUIRE(b["energy_per_frame_J"].is_number());
  REQUIRE(b["uncertainty_per_frame_J"].is_number());
  REQUIRE(b["process_cpu_s_per_frame"].is_number());
  const double measured = b["energy_per_frame_J"].get<double>(), bound = b["uncertainty_per_frame_J"].get<double>();
  const double expected = joules_per_cpu_s * b["process_cpu_s_per_frame"].get<double>();
  CHECK(std::abs(measured - expected) <= bound);
  CHECK(bound < 0.5 * expected);  // an informative bound, not a vacuous one
  CHECK(b["idle_power_W"].get<double>() == Approx(idle_W).epsilon(0.15));
  CHECK(b["pairs_used"] == 2);
  CHECK(b["source"].get<std::string>().find("measured:battery:BAT0 energy_now") == 0);

  // Table 2 shows it beside RAPL's figure, with its source; the frames per second it decoded agree with
  // the CPU time the timed repetitions measured (a check on the frame count, by another meter).
  const std::string t2 = read_text_file(out / "fps33" / "table2.csv", 1 << 24);
  const auto header = t2.substr(0, t2.find('\n'));
  CHECK(header.find("bai8_decode_energy_source,bai8_decode_energy_warnings,bai8_decode_hwmon_energy_uJ_per_frame") !=
        std::string::npos);
  CHECK(header.find("bai8_decode_battery_energy_uJ_per_frame,bai8_decode_battery_energy_uncertainty_uJ,"
                    "bai8_decode_battery_energy_source") != std::string::npos);
  const auto cpu_ns = bai8_cpu_ns_per_frame(out / "fps33" / "table2.csv");
  REQUIRE(cpu_ns);
  const double window_cpu_ns = b["process_cpu_s_per_frame"].get<double>() * 1e9;
  CHECK(window_cpu_ns == Approx(*cpu_ns).epsilon(0.5));
}

TEST_CASE("frontier --meters hwmon: a steady Grace module rail gives net zero within the bound, beside RAPL's column",
          "[cli][frontier][hwmon]") {
  // The fixture's power never changes, so work and idle draw alike: the true net decode energy is 0.
  auto dir = bap::test::scratch_dir("cli-frontier-hwmon");
  Result r = run("frontier --reduced --codecs bapindex --clips jog --meters hwmon --sysfs-root " +
                 (fixture("hwmon-grace") / "sys").string() + " --energy-window 0.05 --progress never --out " +
                 (dir / "f").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const report::CsvTable t = report::read_csv(dir / "f" / "frontier.csv");
  REQUIRE_FALSE(t.rows().empty());
  CHECK(t.column("hwmon_decode_energy_mJ") == t.column("decode_energy_source") + 1);
  for (std::size_t i = 0; i < t.rows().size(); ++i) {
    const std::string source = t.at(i, "hwmon_decode_energy_source");
    INFO(source);
    CHECK(source.find("measured:hwmon:power_meter@hwmon1:power1_average (Module Power Socket 0) power sampled and "
                      "integrated") == 0);
    REQUIRE_FALSE(t.at(i, "hwmon_decode_energy_mJ").empty());
    const double v = std::stod(t.at(i, "hwmon_decode_energy_mJ"));
    const double u = std::stod(t.at(i, "hwmon_decode_energy_uncertainty_mJ"));
    CHECK(u > 0);
    CHECK(std::abs(v) <= u);
    CHECK(t.at(i, "battery_decode_energy_source").find("unavailable:battery not requested") == 0);
  }
}
