// The edges a new user meets: one error line per failure with its documented exit code, paths
// with quotes, plotting without gnuplot, progress lines, `codecs`, `measure`, and a moved install.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "codecs/common/atomic_file.h"
#include "test_data.h"

namespace fs = std::filesystem;
using namespace bap;

namespace {

// POSIX shell single quotes: the test's own way to hand a path to `sh -c` (bapbench uses no shell).
std::string q(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

struct Result {
  int code = -1;
  std::string out, err;
};

// Runs `prefix bapbench args` with stdout and stderr kept apart.
Result sh(const std::string& cmd, const fs::path& scratch) {
  const fs::path err = scratch / "stderr.txt";
  Result r;
  FILE* p = ::popen((cmd + " 2>" + q(err.string())).c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream in(err);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

std::string bapbench() { return q((fs::path(BAPBENCH_BINARY_DIR) / "bench" / "bapbench").string()); }
std::string data(const std::string& f) { return q(bap::test::data_file(f).string()); }

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

// One `bapbench: ` line on stderr and the expected code.
void expect_error(const Result& r, int code, const std::string& contains = "") {
  INFO("stderr: " << r.err << "stdout: " << r.out);
  CHECK(r.code == code);
  CHECK(r.err.rfind("bapbench: ", 0) == 0);
  CHECK(lines(r.err) == 1);
  CHECK(r.err.find("internal error") == std::string::npos);
  if (!contains.empty()) CHECK(r.err.find(contains) != std::string::npos);
}

// --no-frontier: the frontier's own plotting (scripts/plot-frontier) is not covered here; it still
// fails on a quote in --out and runs before summary.md is written (reported to its owner).
const std::string kQuick =
    " --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2 --progress never --no-frontier";

}  // namespace

TEST_CASE("tables: a missing --data folder is an I/O failure (exit 4)", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("ux-nodata");
  expect_error(sh(bapbench() + " tables --data /nonexistent --out " + q((dir / "o").string()), dir), 4, "/nonexistent");
}

TEST_CASE("tables: a clips.csv without a column is bad input at file:1 (exit 3)", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("ux-badmanifest");
  write_file_atomic(dir / "clips.csv", std::string_view("clip,motion,file,source_fps\n02_03,jog,02_03.amc,120\n"));
  expect_error(sh(bapbench() + " tables --data " + q(dir.string()) + " --out " + q((dir / "o").string()), dir), 3,
               (dir / "clips.csv").string() + ":1: no column 'asf'");
}

TEST_CASE("tables: --out naming a regular file is an I/O failure (exit 4)", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("ux-outfile");
  write_file_atomic(dir / "plain", std::string_view("x"));
  expect_error(sh(bapbench() + " tables" + kQuick + " --out " + q((dir / "plain").string()), dir), 4, "not a folder");
  CHECK(read_text_file(dir / "plain", 10) == "x");
}

TEST_CASE("usage errors are one bapbench: line with exit 2", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("ux-usage");
  expect_error(sh(bapbench() + " info /nonexistent/x.amc", dir), 2, "/nonexistent/x.amc");
  expect_error(sh(bapbench() + " info " + data("02_03.amc") + " --fps abc", dir), 2, "--fps");
  expect_error(sh(bapbench() + " info " + data("02_03.amc") + " --fps -5", dir), 2, "--fps");
  expect_error(sh(bapbench() + " tables --fps -3 --out " + q((dir / "o").string()), dir), 2, "--fps");
  expect_error(sh(bapbench() + " tables --min-reps 0 --min-time 0 --out " + q((dir / "o").string()), dir), 2, "--min-reps");
  expect_error(sh(bapbench() + " tables" + kQuick + " --meters perf --events nosuch_event_xyz --out " +
                      q((dir / "o").string()), dir),
               2, "nosuch_event_xyz");
  expect_error(sh(bapbench() + " tables --progress sometimes", dir), 2, "--progress");
  expect_error(sh(bapbench() + " nosuchcommand", dir), 2);
  CHECK(!fs::exists(dir / "o" / "machine.json"));
}

TEST_CASE("bapbench_profile --reps abc is a usage error, not an abort", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("ux-profile-reps");
  Result r = sh(q((fs::path(BAPBENCH_BINARY_DIR) / "bench" / "bapbench_profile").string()) + " --reps abc", dir);
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(r.err.find("--reps: 'abc' is not a positive integer") != std::string::npos);
}

TEST_CASE("measure returns the command's exit status, repeats with -r and refuses only unknown events", "[cli][measure]") {
  auto dir = bap::test::scratch_dir("ux-measure");
  Result r = sh(bapbench() + " measure --events perf::TASK-CLOCK -- sh -c 'exit 3'", dir);
  INFO(r.err);
  CHECK(r.code == 3);
  Result j = sh(bapbench() + " measure -r 3 --json --events perf::TASK-CLOCK -- true", dir);
  INFO(j.err);
  REQUIRE(j.code == 0);
  auto doc = nlohmann::json::parse(j.out);
  CHECK(doc["repeat"] == 3);
  CHECK(doc["exit_codes"].size() == 3);
  expect_error(sh(bapbench() + " measure --events nosuch_a,nosuch_b -- true", dir), 2, "no known event");
  Result some = sh(bapbench() + " measure --events perf::TASK-CLOCK,nosuch_a -- true", dir);
  CHECK(some.code == 0);
  CHECK(some.err.find("unknown event 'nosuch_a'") != std::string::npos);
}

TEST_CASE("codecs lists every registered codec", "[cli][codecs]") {
  auto dir = bap::test::scratch_dir("ux-codecs");
  Result r = sh(bapbench() + " codecs", dir);
  REQUIRE(r.code == 0);
  for (const char* c : {"bapindex", "mpeg4", "mpeg4-fast"}) CHECK(r.out.find(std::string(c) + " (") != std::string::npos);
  Result j = sh(bapbench() + " codecs --json", dir);
  REQUIRE(j.code == 0);
  auto doc = nlohmann::json::parse(j.out);
  CHECK(doc.size() >= 3);
}

TEST_CASE("tables --plots writes into a folder whose name has a space and a quote", "[cli][plots]") {
  auto dir = bap::test::scratch_dir("ux-quote");
  if (sh("command -v gnuplot", dir).code != 0) {
    WARN("gnuplot missing: the plot half of this test needs it (scripts/setup installs gnuplot-nox)");
  }
  const fs::path out = dir / "it's here";
  Result r = sh(bapbench() + " tables --plots" + kQuick + " --out " + q(out.string()), dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* f : {"summary.md", "machine.json", "fps33/fig4_jog.png", "fps33/fig5_jog.svg", "fps33/fig6_jog.svg"})
    CHECK(fs::exists(out / f));
  const std::string svg = read_text_file(out / "fps33" / "fig4_jog.svg", 1 << 24);
  auto mj = nlohmann::json::parse(read_text_file(out / "machine.json", 1 << 24));
  const std::string commit = mj["git_commit"].get<std::string>().substr(0, 12);
  CHECK(svg.find("commit " + commit) != std::string::npos);
  CHECK(svg.find("clip 02_03") != std::string::npos);
  CHECK(svg.find("no meter") != std::string::npos);
  CHECK(read_text_file(out / "summary.md", 1 << 24).find("fps33/fig4_jog.png") != std::string::npos);
}

TEST_CASE("without gnuplot on PATH summary.md and machine.json still appear, and say why", "[cli][plots]") {
  auto dir = bap::test::scratch_dir("ux-nognuplot");
  // A PATH with bash (scripts/plot's interpreter) and nothing else.
  fs::create_directories(dir / "bin");
  fs::create_symlink("/bin/bash", dir / "bin" / "bash");
  const fs::path out = dir / "out";
  Result r = sh("PATH=" + q((dir / "bin").string()) + " " + bapbench() + " tables --plots" + kQuick + " --out " +
                    q(out.string()),
                dir);
  INFO(r.err);
  CHECK(r.code == 4);
  CHECK(r.err.find("bapbench: ") != std::string::npos);
  REQUIRE(fs::exists(out / "machine.json"));
  REQUIRE(fs::exists(out / "summary.md"));
  CHECK(fs::exists(out / "fps33" / "table2.csv"));
  const std::string md = read_text_file(out / "summary.md", 1 << 24);
  CHECK(md.find("The pictures are missing") != std::string::npos);
  CHECK(md.find("gnuplot") != std::string::npos);
}

TEST_CASE("progress: --progress always prints one line per step with elapsed time and ETA, and never prints none", "[cli][progress]") {
  auto dir = bap::test::scratch_dir("ux-progress");
  const std::string base = bapbench() + " tables --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2";
  Result a = sh(base + " --progress always --out " + q((dir / "a").string()), dir);
  REQUIRE(a.code == 0);
  CHECK(a.err.find("[1/1] fps33 02_03") != std::string::npos);
  CHECK(a.err.find("elapsed") != std::string::npos);
  CHECK(a.err.find("ETA") != std::string::npos);
  CHECK(lines(a.err) >= 3);
  Result n = sh(base + " --progress never --threads 1 --json --out " + q((dir / "n").string()), dir);
  REQUIRE(n.code == 0);
  CHECK(n.err.empty());
  auto nj = nlohmann::json::parse(n.out);
  CHECK(nj["clips"] == 1);
  CHECK(nj["plots"] == "not requested");
  auto mj = nlohmann::json::parse(read_text_file(dir / "n" / "machine.json", 1 << 24));
  CHECK(mj["options"]["threads"] == 1);
  Result s = sh(bapbench() + " search " + data("02_03.amc") + " --fps 33 --f 0.6 --nd-step 8 --progress always --json", dir);
  REQUIRE(s.code == 0);
  CHECK(s.err.find("QCP search") != std::string::npos);
  auto sj = nlohmann::json::parse(s.out);
  CHECK(sj["grid_points"].get<int>() > 0);
  CHECK(sj.contains("best"));
}

TEST_CASE("an installed, then moved, bapbench finds its data, profiles and scripts", "[cli][install]") {
  auto dir = bap::test::scratch_dir("ux-install");
  Result i = sh("cmake --install " + q(BAPBENCH_BINARY_DIR) + " --prefix " + q((dir / "p").string()), dir);
  INFO(i.err);
  REQUIRE(i.code == 0);
  fs::rename(dir / "p", dir / "moved here");
  const fs::path bin = dir / "moved here" / "bin" / "bapbench";
  Result v = sh("cd / && env -u BAPBENCH_HOME " + q(bin.string()) + " --version", dir);
  REQUIRE(v.code == 0);
  CHECK(v.out.find("resources: " + (dir / "moved here" / "share" / "bapbench").string()) != std::string::npos);
  CHECK(v.out.find("commit ") != std::string::npos);
  Result t = sh("cd / && env -u BAPBENCH_HOME " + q(bin.string()) + " tables" + kQuick + " --out " +
                    q((dir / "run").string()),
                dir);
  INFO(t.err);
  CHECK(t.code == 0);
  CHECK(fs::exists(dir / "run" / "machine.json"));
}
