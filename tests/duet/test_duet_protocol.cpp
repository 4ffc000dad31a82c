// The duet's worker protocol, driven as a user would: `bapbench duet` with stand-in workers
// (tests/duet/fake-worker) that answer fixed values, die, hang or refuse their options, and with real ones.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "reports/csv.h"
#include "shell_command.h"

namespace fs = std::filesystem;
using bap::test::run_command;

namespace {
const std::string kBin = std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench";
const std::string kFake = std::string(BAPBENCH_SOURCE_DIR) + "/tests/duet/fake-worker";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("bapbench-test-duet-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

int lines_of(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// stderr only (stdout is dropped), and the exit status.
bap::test::ShellResult duet_stderr(const std::string& args) {
  return run_command(kBin + " duet " + args + " --progress never 2>&1 >/dev/null");
}
}  // namespace

TEST_CASE("duet protocol: fixed answers give their exact ratio, in compare's columns") {
  const fs::path out = fresh_dir("fixed");
  const auto r = run_command(kBin + " duet " + kFake + " " + kFake + " --b-args '--value 125' --rounds 8 --out " +
                             out.string() + " --progress never");
  REQUIRE(r.code == 0);
  const auto csv = bap::report::read_csv(out / "duet.csv");
  REQUIRE(csv.rows().size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(std::stod(csv.at(i, "ratio")) == Approx(1.25));
    CHECK(csv.at(i, "verdict") == "slower");
    CHECK(csv.at(i, "rounds_a") == "8");
  }
  std::ifstream j(out / "duet.json");
  const auto json = nlohmann::json::parse(j);
  CHECK(json.at("method") == "duet");
  CHECK(json.at("duet").at("rounds") == 8);
  CHECK(fs::exists(out / "duet.md"));
  fs::remove_all(out);
}

TEST_CASE("duet protocol: a worker that dies ends the duet with one line, exit 4, nothing written") {
  const fs::path out = fresh_dir("dies");
  const auto r = duet_stderr(kFake + " " + kFake + " --b-args '--mode die-after:3' --rounds 20 --out " + out.string());
  CHECK(r.code == 4);
  CHECK(lines_of(r.out) == 1);
  CHECK(r.out.find("worker B") != std::string::npos);
  CHECK(r.out.find("exited while timing") != std::string::npos);
  CHECK(r.out.find("exit status 3") != std::string::npos);
  CHECK(r.out.find("dying on purpose") != std::string::npos);  // the worker's own last message
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("duet protocol: a worker that hangs is killed after --worker-timeout, exit 4, nothing written") {
  const fs::path out = fresh_dir("hangs");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = duet_stderr(kFake + " " + kFake + " --a-args '--mode hang-after:2' --worker-timeout 1 --out " + out.string());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(r.code == 4);
  CHECK(lines_of(r.out) == 1);
  CHECK(r.out.find("worker A") != std::string::npos);
  CHECK(r.out.find("gave no answer within 1 s") != std::string::npos);
  CHECK(s < 20);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("duet protocol: refused worker options are a usage error, garbage answers an I/O failure") {
  const fs::path out = fresh_dir("refused");
  auto r = duet_stderr(kFake + " " + kFake + " --b-args '--mode refuse' --out " + out.string());
  CHECK(r.code == 2);
  CHECK(lines_of(r.out) == 1);
  CHECK(r.out.find("'avx9' is not a decoder") != std::string::npos);
  r = duet_stderr(kFake + " " + kFake + " --b-args '--mode garbage' --out " + out.string());
  CHECK(r.code == 4);
  CHECK(r.out.find("answered 'ok what'") != std::string::npos);
  r = duet_stderr(kFake + " /nonexistent/bapbench --out " + out.string());
  CHECK(r.code == 4);
  CHECK(r.out.find("cannot start /nonexistent/bapbench") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("duet protocol: real workers, one binary against itself and against a decoder this CPU lacks") {
  const fs::path out = fresh_dir("real");
  const std::string sel = " --clips jog --no-native --codecs bai8,mpeg4-fast --cells decode,sample --rounds 4 --out " + out.string();
  auto r = run_command(kBin + " duet " + kBin + " " + kBin + sel + " --progress never");
  REQUIRE(r.code == 0);
  const auto csv = bap::report::read_csv(out / "duet.csv");
  CHECK(csv.rows().size() == 4);  // bai8 and mpeg4-fast: decode and sample
  for (std::size_t i = 0; i < csv.rows().size(); ++i) {  // timings are benchmarks: no verdict asserted
    CHECK(csv.at(i, "rounds_a") == "4");
    CHECK(std::stod(csv.at(i, "median_a")) > 0);
    CHECK(csv.at(i, "basis") == "paired");
  }
  fs::remove_all(out);
  r = duet_stderr(kBin + " " + kBin + " --b-args '--decoder avx9'" + sel);
  CHECK(r.code == 2);
  CHECK(lines_of(r.out) == 1);
  CHECK(r.out.find("avx9") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}
