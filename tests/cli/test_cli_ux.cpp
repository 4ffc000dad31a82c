// The edges a new user meets: one error line per failure with its documented exit code, paths
// with quotes, plotting without gnuplot, progress lines, `codecs`, `measure`, and a moved install.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <set>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "base/atomic_file.h"
#include "reports/csv.h"
#include "shell_command.h"
#include "test_data.h"

namespace fs = std::filesystem;
using namespace bap;

namespace {

std::string q(const std::string& s) { return bap::test::shell_quote(s); }
using Result = bap::test::SplitResult;

// Runs `prefix bapbench args` with stdout and stderr kept apart.
Result sh(const std::string& cmd, const fs::path& scratch) { return bap::test::run_split(cmd, (scratch / "stderr.txt").string()); }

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

// One clip, one rate, short timings; the reduced frontier (and its pictures, with --plots) included.
const std::string kQuick = " --clips jog --no-native --max-nd-values 3 --min-time 0.01 --min-reps 2 --progress never";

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
  expect_error(sh(bapbench() + " info /nonexistent/x.amc", dir), 4, "/nonexistent/x.amc: no such file");  // I/O, not usage
  expect_error(sh(bapbench() + " info " + data("02_03.amc") + " --fps abc", dir), 2, "--fps");
  expect_error(sh(bapbench() + " info " + data("02_03.amc") + " --fps -5", dir), 2, "--fps");
  expect_error(sh(bapbench() + " tables --fps -3 --out " + q((dir / "o").string()), dir), 2, "--fps");
  expect_error(sh(bapbench() + " tables --min-reps 0 --min-time 0 --out " + q((dir / "o").string()), dir), 2, "--min-reps");
  expect_error(sh(bapbench() + " tables" + kQuick + " --meters perf --events nosuch_event_xyz --out " +
                      q((dir / "o").string()), dir),
               2, "nosuch_event_xyz");
  expect_error(sh(bapbench() + " tables --progress sometimes", dir), 2, "--progress");
  expect_error(sh(bapbench() + " nosuchcommand", dir), 2);
  CHECK(!fs::exists(dir / "o"));  // no folder is made before every option is checked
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
  const std::string md = read_text_file(out / "summary.md", 1 << 24);
  CHECK(md.find("fps33/fig4_jog.png") != std::string::npos);
  // The frontier's pictures too (scripts/plot-frontier), drawn after summary.md and machine.json were written.
  REQUIRE(fs::exists(out / "fps33" / "frontier" / "frontier_02_03_size.svg"));
  const std::string fsvg = read_text_file(out / "fps33" / "frontier" / "frontier_02_03_size.svg", 1 << 24);
  CHECK(fsvg.find("commit " + commit) != std::string::npos);
  CHECK(fsvg.find("meter: ") != std::string::npos);
  CHECK(md.find("fps33/frontier/frontier_02_03_size.png") != std::string::npos);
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
  CHECK(a.err.find("[0/1] fps33 02_03") != std::string::npos);  // finished units, then ETA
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

TEST_CASE("tables --time-limit: cut short, it writes what it has, lists what it skipped and exits 5", "[cli][time-limit]") {
  auto dir = bap::test::scratch_dir("ux-time-limit");
  const fs::path out = dir / "o";
  // A limit that has passed before the first clip: every clip and the frontier are skipped.
  Result r = sh(bapbench() + " tables --clips jog,walk --max-nd-values 3 --min-time 0.01 --min-reps 2 --progress never"
                " --time-limit 0.000001 --json --out " + q(out.string()), dir);
  INFO(r.err);
  CHECK(r.code == 5);
  CHECK(r.err.rfind("bapbench: ", 0) == 0);
  CHECK(r.err.find("cut short by --time-limit") != std::string::npos);
  REQUIRE(fs::exists(out / "machine.json"));
  const auto mj = nlohmann::json::parse(read_text_file(out / "machine.json", 1 << 24));
  CHECK(mj["time_limit"]["cut_short"] == true);
  std::set<std::string> skipped;
  for (const auto& s : mj["time_limit"]["skipped"]) skipped.insert(s.get<std::string>());
  CHECK(skipped.count("fps33 02_03"));
  CHECK(skipped.count("fps33 02_01"));
  CHECK(skipped.count("native 02_03"));
  CHECK(skipped.count("fps33/frontier (the whole reduced frontier)"));
  const std::string md = read_text_file(out / "summary.md", 1 << 24);
  CHECK(md.find("## Cut short (--time-limit 1e-06 s)") != std::string::npos);
  CHECK(md.find("- native 02_01") != std::string::npos);
  CHECK(report::read_csv(out / "fps33" / "table1.csv").rows().empty());
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["cut_short"] == true);
  // No limit: no section, exit 0.
  Result ok = sh(bapbench() + " tables" + kQuick + " --no-frontier --time-limit 600 --out " + q((dir / "ok").string()), dir);
  CHECK(ok.code == 0);
  CHECK(read_text_file(dir / "ok" / "summary.md", 1 << 24).find("Cut short") == std::string::npos);
}

TEST_CASE("search --time-limit: exit 5 with the tasks searched and skipped", "[cli][time-limit]") {
  auto dir = bap::test::scratch_dir("ux-search-limit");
  Result r = sh(bapbench() + " search " + data("02_03.amc") + " --fps 33 --nd-step 8 --time-limit 0.000001 --json -o " +
                    q((dir / "grid.csv").string()),
                dir);
  INFO(r.err);
  CHECK(r.code == 5);
  CHECK(r.err.find("cut short by --time-limit") != std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["cut_short"] == true);
  CHECK(j["tasks_skipped"] == j["tasks_total"]);
  CHECK(j["grid_points"] == 0);
  CHECK(report::read_csv(dir / "grid.csv").rows().empty());
}

namespace {

// Numeric CSV columns carry their unit as a `_`-separated token of the name (mpeg4_def_cm,
// bai_encode_ms_median, wnic_energy_mJ_128kbps), or name a companion `<prefix>_unit` column
// (mpeg4_decode_cost_per_frame with mpeg4_decode_cost_unit). Count nouns are units too.
const std::set<std::string> kUnitTokens = {
    "cm", "units", "bytes", "ns", "ms", "s", "mJ", "uJ", "mW", "fps", "frames", "cycles", "instructions", "ticks",
    "bits", "pct", "reps", "values", "points", "threads", "cpus", "calls", "steps", "tasks", "switches", "migrations",
    "mhz",
    "ratio", "over", "cv", "n"};  // dimensionless: a ratio (a_over_b), a coefficient of variation, a count
// Numeric columns without a unit, each for a reason.
const std::set<std::string> kDimensionless = {
    "f",                         // the paper's budget fraction of the raw 4mn bytes (eq. 6)
    "fdf", "nd", "nd_step",      // the paper's FDF (a count of float columns) and nd (rows per segment)
    "merit",                     // M = T^gamma * DEF^delta (eq. 9)
    "frame", "rep", "round",     // an index
    "decode_cpu",                // a CPU number
    "load_before", "load_after", "load_1min",  // the 1-minute load average
    "value"};                    // samples.csv: the row's `unit` cell names it
const std::vector<std::string> kDimensionlessSuffixes = {"_fdf", "_nd"};  // a QCP choice's FDF and nd (table2)
// Text columns, by name or by the suffix of generated names; the test checks they hold no number.
const std::vector<std::string> kTextSuffixes = {"_source", "_meter", "_unit", "_stop", "_warnings", "_params",
                                                "_pinning", "_settings"};
const std::set<std::string> kText = {"motion", "clip", "codec", "settings", "params", "series", "note", "code", "kind",
                                     "text", "measure", "unit", "meter", "decode_pinning", "bai_params",
                                     "mpeg4_params", "energy_source", "time_source", "wnic_source", "sample_cost", "budget_row"};

std::vector<std::string> tokens(const std::string& h) {
  std::vector<std::string> t;
  std::string cur;
  for (char c : h) {
    if (c == '_' || c == '.') {
      t.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  t.push_back(cur);
  return t;
}

bool is_number(const std::string& v) {
  if (v.empty()) return false;
  char* end = nullptr;
  std::strtod(v.c_str(), &end);
  return end == v.c_str() + v.size();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Every problem of one CSV's header, "file: column: why".
std::vector<std::string> header_problems(const fs::path& file) {
  std::vector<std::string> bad;
  const std::string text = read_text_file(file, 1 << 28);
  // One line ending: CRLF (RFC 4180), never a bare LF outside a quoted field.
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (!quoted && text[i] == '\n' && (i == 0 || text[i - 1] != '\r'))
      bad.push_back(file.string() + ": a bare LF at byte " + std::to_string(i));
  }
  const report::CsvTable t = report::parse_csv(text, file.string());
  const auto& h = t.header();
  const std::set<std::string> names(h.begin(), h.end());
  for (std::size_t c = 0; c < h.size(); ++c) {
    const std::string& name = h[c];
    for (unsigned char ch : name)
      if (ch < 0x20 || ch > 0x7e) bad.push_back(file.string() + ": " + name + ": not printable ASCII");
    std::vector<std::string> cells;
    for (const auto& row : t.rows()) cells.push_back(row.at(c));
    const bool any_number = std::any_of(cells.begin(), cells.end(), is_number);
    const auto tk = tokens(name);
    bool unit = std::any_of(tk.begin(), tk.end(), [](const std::string& x) { return kUnitTokens.count(x) > 0; });
    std::string prefix;  // a companion <prefix>_unit column
    for (std::size_t k = 0; k + 1 < tk.size() && !unit; ++k) {
      prefix += (k ? "_" : "") + tk[k];
      unit = names.count(prefix + "_unit") > 0;
    }
    const bool text_name = kText.count(name) > 0 ||
                           std::any_of(kTextSuffixes.begin(), kTextSuffixes.end(),
                                       [&](const std::string& s) { return ends_with(name, s); });
    const bool boolean = !cells.empty() && std::all_of(cells.begin(), cells.end(), [](const std::string& v) {
      return v == "true" || v == "false";
    });
    const bool flag01 = !cells.empty() && std::all_of(cells.begin(), cells.end(), [](const std::string& v) {
      return v == "1" || v == "0";
    });
    const bool dimensionless = kDimensionless.count(name) > 0 ||
                               std::any_of(kDimensionlessSuffixes.begin(), kDimensionlessSuffixes.end(),
                                           [&](const std::string& s) { return ends_with(name, s); });
    if (text_name && any_number) bad.push_back(file.string() + ": " + name + ": listed as text but holds a number");
    else if (text_name || unit || dimensionless) continue;
    else if (boolean) continue;
    else bad.push_back(file.string() + ": " + name + ": no unit token, no companion _unit column, not listed" +
                       (flag01 ? " (a 0/1 flag? write true/false)" : ""));
  }
  return bad;
}

}  // namespace

TEST_CASE("every CSV of a default tables run, the search grid and positions: units in numeric headers, ASCII, CRLF",
          "[cli][csv]") {
  auto dir = bap::test::scratch_dir("ux-headers");
  const fs::path out = dir / "run";
  // The default run's files on one clip (both rates, the frontier): the same files, with fewer rows.
  Result r = sh(bapbench() + " tables --clips jog --max-nd-values 3 --min-time 0.01 --min-reps 2 --progress never --out " +
                    q(out.string()),
                dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  REQUIRE(sh(bapbench() + " search " + data("02_03.amc") + " --fps 33 --f 0.6 --nd-step 40 --both-layouts -o " +
                 q((dir / "grid.csv").string()), dir).code == 0);
  REQUIRE(sh(bapbench() + " positions " + data("02_03.amc") + " --frames 1:5 -o " + q((dir / "positions.csv").string()),
             dir).code == 0);
  std::vector<fs::path> files = {dir / "grid.csv", dir / "positions.csv"};
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.path().extension() == ".csv") files.push_back(e.path());
  std::set<std::string> names;
  for (const auto& f : files) names.insert(fs::relative(f, dir).string());
  for (const char* f : {"run/fps33/table1.csv", "run/fps33/table2.csv", "run/fps33/table3.csv", "run/fps33/fig4_jog.csv",
                        "run/fps33/fig5_jog.csv", "run/fps33/fig6_jog.csv", "run/fps33/samples.csv",
                        "run/fps33/provenance.csv", "run/fps33/frontier/frontier.csv", "run/native/table2.csv"})
    CHECK(names.count(f));
  std::vector<std::string> bad;
  for (const auto& f : files)
    for (auto& b : header_problems(f)) bad.push_back(std::move(b));
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  INFO(all);
  CHECK(bad.empty());
}

TEST_CASE("--help of every subcommand names each value's type (never TEXT) and marks what is required", "[cli][help]") {
  auto dir = bap::test::scratch_dir("ux-help");
  Result top = sh(bapbench() + " --help", dir);
  REQUIRE(top.code == 0);
  CHECK(top.out.find("5 cut short by --time-limit") != std::string::npos);
  // The subcommands, as --help lists them (two-space indent, a name, then its help).
  std::vector<std::string> subs;
  std::istringstream in(top.out.substr(top.out.find("Subcommands:")));
  for (std::string line; std::getline(in, line);)
    if (line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') subs.push_back(line.substr(2, line.find(' ', 2) - 2));
  REQUIRE(subs.size() >= 13);
  for (const auto& s : subs) {
    Result h = sh(bapbench() + " " + s + " --help", dir);
    INFO(s << " --help:\n" << h.out);
    CHECK(h.code == 0);
    CHECK(h.out.find(" TEXT") == std::string::npos);
    CHECK(h.out.find(":FILE") == std::string::npos);  // the validator's echo of the type
  }
  // Required values say so; typed defaults show.
  CHECK(sh(bapbench() + " positions --help", dir).out.find("-o,--out,--output FILE REQUIRED") != std::string::npos);
  CHECK(sh(bapbench() + " encode --help", dir).out.find("--step INT") != std::string::npos);
  const std::string tables = sh(bapbench() + " tables --help", dir).out;
  CHECK(tables.find("--min-reps INT") != std::string::npos);
  CHECK(tables.find("--time-limit SECONDS") != std::string::npos);
  CHECK(tables.find("--shard K/N") != std::string::npos);
  CHECK(sh(bapbench() + " frontier --fps -1", dir).code == 2);
}

TEST_CASE("merge refuses a shard that --time-limit cut short", "[cli][time-limit]") {
  auto dir = bap::test::scratch_dir("ux-merge-cut");
  const std::string base = bapbench() + " tables --clips jog,jump --no-native --no-frontier --max-nd-values 3"
                                        " --min-time 0.01 --min-reps 2 --progress never";
  // The xxh64 split puts jog (02_03) in shard 1 and jump (16_01) in shard 2.
  REQUIRE(sh(base + " --shard 1/2 --out " + q((dir / "s1").string()), dir).code == 0);
  REQUIRE(sh(base + " --shard 2/2 --time-limit 0.000001 --out " + q((dir / "s2").string()), dir).code == 5);
  expect_error(sh(bapbench() + " merge " + q((dir / "m").string()) + " " + q((dir / "s1").string()) + " " +
                      q((dir / "s2").string()), dir),
               2, "cut short by --time-limit");
  CHECK(!fs::exists(dir / "m" / "machine.json"));
}
