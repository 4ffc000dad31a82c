// bapbench report's data (reports/report_data.cpp) on small run folders written here: what the page
// is given must be what the folders hold. The page itself is tested in a browser (tests/report/*.mjs).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/spawn.h"
#include "reports/report.h"
#include "shell_command.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace bap;
using namespace bap::report;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("bap-report-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string fmt_row(const char* codec, int rep, double v) {
  return std::string("02_03,") + codec + ",decode_cpu_ns_per_frame,ns,thread-cputime," + std::to_string(rep) + "," +
         std::to_string(v) + "\r\n";
}

// A tables run as compare_load reads it: machine.json and fps33/samples.csv, one clip, two codecs,
// eight samples each. `step` scales codec "slow"'s samples.
fs::path make_run(const fs::path& dir, const std::string& commit, const std::string& cpu, double step = 1.0) {
  json m = {{"schema_version", 1},
            {"git_commit", commit},
            {"folders", {"fps33"}},
            {"data", {{{"clip", "02_03"}}}},
            {"options", json::object()},
            {"date", "2026-12-25T00:00:00Z"},
            {"machine", {{"cpu", {{"vendor", "GenuineTest"}, {"family", 6}, {"model", cpu.size()}, {"stepping", 1},
                                  {"model_name", cpu}}}, {"kernel", "Linux test"}}}};
  write(dir / "machine.json", m.dump(2));
  static const double pattern[] = {0.013, -0.021, 0.004, 0.029, -0.008, -0.027, 0.017, -0.002};
  std::string csv = "clip,codec,measure,unit,meter,rep,value\r\n";
  for (const char* codec : {"slow", "steady"})
    for (int i = 0; i < 8; ++i) {
      const double base = std::string(codec) == "slow" ? 100 * step : 50;
      csv += fmt_row(codec, i, base * (1 + pattern[i]));
    }
  write(dir / "fps33" / "samples.csv", csv);
  return dir;
}

}  // namespace

TEST_CASE("each table column's provenance is its *_source column", "[report]") {
  const std::vector<std::string> h = {"clip",                           "mpeg4_decode_cost_per_frame",
                                      "mpeg4_decode_cost_source",       "mpeg4_decode_cost_per_frame_n",
                                      "mpeg4_energy_mJ_128kbps",        "energy_source",
                                      "bai8_bytes",                     "mpeg4_decode_cycles_per_frame",
                                      "mpeg4_decode_cycles_source",     "bai_fdf0_over_mpeg4_energy_128kbps"};
  const std::vector<int> expected = {-1, 2, -1, 2, 5, -1, -1, 8, -1, 5};
  CHECK(source_columns(h) == expected);
}

TEST_CASE("five commits with one step: one change point, at that commit", "[report]") {
  TempDir t;
  ReportOptions o;
  const std::vector<std::string> commits = {"c1", "c2", "c3", "c4", "c5"};
  for (std::size_t k = 0; k < commits.size(); ++k)
    o.runs.push_back(make_run(t.path / commits[k], commits[k], "Test CPU A", k >= 2 ? 1.5 : 1.0));
  const json d = report_data(o);
  REQUIRE(d["commits"].size() == 1);
  const json& g = d["commits"][0];
  REQUIRE(g["commits"].size() == 5);
  CHECK(g["commits"][2]["commit"] == "c3");
  REQUIRE(g["cells"].size() == 2);
  for (const auto& cell : g["cells"]) {
    INFO(cell["codec"]);
    REQUIRE(cell["points"].size() == 5);
    if (cell["codec"] == "slow") {
      REQUIRE(cell["change_points"].size() == 1);
      CHECK(cell["change_points"][0]["commit"] == "c3");
      CHECK(cell["change_points"][0]["after"] == "c2");
      CHECK(cell["change_points"][0]["ratio"].get<double>() == Approx(1.5).epsilon(0.01));
      CHECK(cell["change_points"][0]["below_floor"] == false);
      // The median of commit c1's eight samples: sorted, the middle two are 100 · (1 − 0.002) and
      // 100 · (1 + 0.004), so 100.1.
      CHECK(cell["points"][0]["median"].get<double>() == Approx(100.1).epsilon(1e-4));
      CHECK(cell["points"][0]["n"] == 8);
      CHECK(cell["points"][0].contains("lo"));  // 8 samples: a 95 % interval exists
    } else {
      CHECK(cell["change_points"].empty());
    }
  }
}

TEST_CASE("runs of two CPUs side by side, with a compare verdict beside run B", "[report]") {
  TempDir t;
  const fs::path a = make_run(t.path / "a", "c1", "Test CPU A");
  const fs::path b = make_run(t.path / "b", "c1", "Test CPU B", 1.2);
  const fs::path b2 = make_run(t.path / "b2", "c2", "Test CPU B", 1.2);
  write(t.path / "compare.csv",
        "folder,clip,codec,measure,verdict,ratio,ratio_ci_low,ratio_ci_high,basis,note,run_a,run_b\r\n"
        "fps33,02_03,slow,decode_cpu_ns_per_frame,slower,1.2,1.15,1.25,raw,," + a.string() + "," + b.string() + "\r\n");
  ReportOptions o;
  o.runs = {a, b, b2};
  o.compares = {t.path / "compare.csv"};
  const json d = report_data(o);
  CHECK(d["runs"][0]["cpu"] == "Test CPU A");
  CHECK(d["runs"][1]["cpu"] == "Test CPU B");
  // One series per CPU type: B's two commits, A's one.
  REQUIRE(d["commits"].size() == 2);
  CHECK(d["commits"][0]["commits"].size() == 1);
  CHECK(d["commits"][1]["commits"].size() == 2);
  const json& cells = d["machines"]["cells"];
  REQUIRE(cells.size() == 2);
  const json& slow = cells[0]["codec"] == "slow" ? cells[0] : cells[1];
  REQUIRE(slow["runs"].size() == 3);
  REQUIRE(slow["compare"].size() == 1);
  CHECK(slow["compare"][0]["run_a"] == 0);
  CHECK(slow["compare"][0]["run_b"] == 1);
  CHECK(slow["compare"][0]["verdict"] == "slower");
  CHECK(slow["compare"][0]["lo"].get<double>() == Approx(1.15));
  CHECK(d["machines"]["compare_files"][0]["matched"] == 1);

  // The same verdict from `compare --json`, its run_a at the top and an adjusted basis.
  write(t.path / "compare.json",
        json({{"run_a", a.string()},
              {"cells", {{{"folder", "fps33"}, {"clip", "02_03"}, {"codec", "steady"}, {"measure", "decode_cpu_ns_per_frame"},
                          {"verdict", "faster"}, {"basis", "adjusted"}, {"ratio", 0.5}, {"adjusted_ratio", 0.8},
                          {"adjusted_ci_low", 0.75}, {"adjusted_ci_high", 0.85}, {"run_b", b2.string()}}}}})
            .dump());
  o.compares = {t.path / "compare.json"};
  const json j = report_data(o);
  const json& steady = j["machines"]["cells"][0]["codec"] == "steady" ? j["machines"]["cells"][0] : j["machines"]["cells"][1];
  REQUIRE(steady["compare"].size() == 1);
  CHECK(steady["compare"][0]["run_a"] == 0);
  CHECK(steady["compare"][0]["run_b"] == 2);
  CHECK(steady["compare"][0]["ratio"] == 0.8);  // the adjusted ratio, which the verdict judged
  CHECK(steady["compare"][0]["hi"] == 0.85);
}

TEST_CASE("a frontier run's rows and equal-error cells as the CSVs hold them", "[report]") {
  TempDir t;
  const fs::path r = t.path / "f";
  write(r / "machine.json",
        json({{"schema_version", 1}, {"git_commit", "c1"}, {"folders", json::array()}, {"data", json::array()},
              {"machine", {{"cpu", {{"model_name", "Test CPU"}}}}}}).dump());
  const std::string head =
      "clip,motion,fps,codec,settings,bytes,max_error_cm,def_cm,p99_cm,rms_cm,decode_cost_per_frame,decode_cost_unit,"
      "decode_cost_source,sample_ns_per_pose,sample_ns_source,sample_cost,pareto_max,pareto_def\r\n";
  write(r / "frontier.csv", head +
                                "02_03,jog,33,zfp,tolerance=8,5000,0.01,0.005,0.008,0.004,300,ns,measured:thread-cputime,"
                                "90,measured:thread-cputime,O(1),true,true\r\n"
                                "02_03,jog,33,zfp,tolerance=64,3000,0.1,0.05,0.08,0.04,,,unavailable:perf,,"
                                "unavailable:x,,true,false\r\n");
  write(r / "frontier_equal_error.csv",
        "clip,fps,codec,max_error_cm,bytes,note\r\n02_03,33,zfp,0.05,3873,log-log between tolerance=8 and tolerance=64\r\n");
  ReportOptions o;
  o.runs = {r};
  const json d = report_data(o);
  const json& f = d["runs"][0]["frontiers"][0];
  REQUIRE(f["rows"].size() == 2);
  CHECK(f["strings"][f["rows"][0][3].get<std::size_t>()] == "zfp");  // text cells are interned
  CHECK(f["rows"][0][3] == f["rows"][1][3]);
  CHECK(f["strings"][f["rows"][1][4].get<std::size_t>()] == "tolerance=64");
  CHECK(f["rows"][0][5] == 5000);
  CHECK(f["rows"][1][10].is_null());  // an empty cost stays empty, never a 0
  CHECK(f["rows"][0][16] == true);
  const json& e = f["equal_error"]["rows"];
  REQUIRE(e.size() == 1);
  CHECK(e[0]["bytes"] == "3873");
  REQUIRE(e[0]["points"].size() == 2);
  CHECK(e[0]["points"][0]["row"] == 0);
  CHECK(e[0]["points"][1]["row"] == 1);
  // Machines and commits need decode samples: a frontier run has none.
  CHECK(d["machines"]["cells"].empty());

  write(r / "frontier.csv", head + "02_03,jog,33,zfp,tolerance=8,lots,0.01,0.005,0.008,0.004,300,ns,m,90,m,,true,true\r\n");
  try {
    report_data(o);
    FAIL("a malformed frontier.csv was read");
  } catch (const InputError& err) {
    CHECK(std::string(err.what()) == (r / "frontier.csv").string() + ":2: bytes 'lots' is not a number");
  }
}

TEST_CASE("a folder that is not a run is refused, naming the file", "[report]") {
  TempDir t;
  ReportOptions o;
  o.runs = {t.path / "missing"};
  CHECK_THROWS_AS(report_data(o), IoError);
  fs::create_directories(t.path / "empty");
  o.runs = {t.path / "empty"};
  try {
    report_data(o);
    FAIL("a folder without machine.json was read");
  } catch (const InputError& err) {
    CHECK(err.file() == (t.path / "empty" / "machine.json").string());
    CHECK(std::string(err.what()).find("missing") != std::string::npos);
  }
  o.runs = {make_run(t.path / "ok", "c1", "Test CPU")};
  o.profiles = {{"c1", t.path / "profile.csv"}};
  write(t.path / "profile.csv", "codec,clip\r\nmpeg4,02_03\r\n");
  try {
    report_data(o);
    FAIL("a profile.csv without instructions_per_frame was read");
  } catch (const InputError& err) {
    CHECK(std::string(err.what()) == (t.path / "profile.csv").string() + ":1: no column instructions_per_frame");
  }
}

TEST_CASE("profile counts per commit, in commit order", "[report]") {
  TempDir t;
  ReportOptions o;
  o.runs = {make_run(t.path / "r1", "c1", "Test CPU"), make_run(t.path / "r2", "c2", "Test CPU")};
  write(t.path / "p2.csv", "codec,clip,instructions_per_frame\r\nmpeg4,02_03,1200.5\r\n");
  write(t.path / "p1.csv", "codec,clip,instructions_per_frame\r\nmpeg4,02_03,1000.25\r\n");
  o.profiles = {{"c2", t.path / "p2.csv"}, {"c1", t.path / "p1.csv"}};
  const json d = report_data(o);
  const json& p = d["profiles"];
  REQUIRE(p["commits"].size() == 2);
  CHECK(p["commits"][0]["commit"] == "c1");
  REQUIRE(p["series"].size() == 1);
  CHECK(p["series"][0]["values"][0] == 1000.25);
  CHECK(p["series"][0]["values"][1] == 1200.5);
}

TEST_CASE("commits ordered by git history, and one outside it refused", "[report]") {
  const std::string list = capture_output({"git", "-C", BAPBENCH_SOURCE_DIR, "rev-list", "--max-count=2", "HEAD"});
  if (list.find('\n') == std::string::npos) {
    WARN("fewer than two commits in " BAPBENCH_SOURCE_DIR ": the ordering is not checked");
  } else {
    const std::string head = list.substr(0, list.find('\n')), parent = list.substr(list.find('\n') + 1);
    CHECK(order_commits({head + "-dirty", head, parent}, BAPBENCH_SOURCE_DIR) ==
          std::vector<std::string>{parent, head, head + "-dirty"});
  }
  CHECK_THROWS_AS(order_commits({"0000000000000000000000000000000000000000"}, BAPBENCH_SOURCE_DIR), UsageError);
}

TEST_CASE("the page is one file with no way out, and keeps foreign files", "[report]") {
  TempDir t;
  // A folder name that would end the data's script element if it were not escaped.
  ReportOptions o;
  o.runs = {make_run(t.path / "x</script><img src=http:y>", "c1", "Test CPU")};
  const fs::path page = write_report(t.path / "out", o);
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t closes = 0;
  for (auto k = html.find("</script>"); k != std::string::npos; k = html.find("</script>", k + 1)) ++closes;
  CHECK(closes == 2);  // the data's and the code's, nothing from the data
  CHECK(html.find("<img") == std::string::npos);
  CHECK(html.find("default-src 'none'") != std::string::npos);
  for (const char* ref : {"src=\"", "href=\"http", "@import", "url("}) {
    INFO(ref);
    CHECK(html.find(ref) == std::string::npos);
  }
  // Its own page it replaces; another index.html it keeps unless --force.
  CHECK_NOTHROW(write_report(t.path / "out", o));
  write(t.path / "mine" / "index.html", "<html>my notes</html>");
  CHECK_THROWS_AS(write_report(t.path / "mine", o), UsageError);
  o.force = true;
  CHECK_NOTHROW(write_report(t.path / "mine", o));
}

TEST_CASE("bapbench report: one line naming the file, and the documented exit code", "[report][cli]") {
  TempDir t;
  std::string bin = BAPBENCH_BINARY_DIR;  // += not +: GCC 12 -Warray-bounds misfires on literal + string
  bin += "/bench/bapbench report ";
  const std::string out = " -o '" + (t.path / "out").string() + "' 2>&1";
  auto run = [&](const std::string& args) { return bap::test::run_command(bin + args + out); };
  // A folder that does not exist: I/O, 4.
  auto r = run("'" + (t.path / "nope").string() + "'");
  CHECK(r.code == 4);
  CHECK(r.out == "bapbench: " + (t.path / "nope").string() + ": not a folder\n");
  // A folder that is not a run: bad input, 3, naming its machine.json.
  fs::create_directories(t.path / "empty");
  r = run("'" + (t.path / "empty").string() + "'");
  CHECK(r.code == 3);
  CHECK(r.out.rfind("bapbench: " + (t.path / "empty" / "machine.json").string() + ": missing", 0) == 0);
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  // A malformed option: usage, 2.
  const fs::path ok = make_run(t.path / "ok", "c1", "Test CPU");
  r = run("'" + ok.string() + "' --profile nocommit");
  CHECK(r.code == 2);
  CHECK(r.out == "bapbench: report: --profile: 'nocommit' is not COMMIT=FILE\n");
  // A good run: the page, and a line saying where.
  r = run("'" + ok.string() + "'");
  CHECK(r.code == 0);
  CHECK(fs::exists(t.path / "out" / "index.html"));
  CHECK(r.out.rfind("wrote " + (t.path / "out" / "index.html").string(), 0) == 0);
}
