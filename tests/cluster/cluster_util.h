#pragma once
// Helpers of the cluster tests: run a command, find the shared corpus, and compare the deterministic
// columns of two `tables` folders (a single-process run and a merge of shards).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "reports/csv.h"
#include "shell_command.h"
#include "test_data.h"

namespace bap::test {

using Result = ShellResult;  // out: stdout and stderr together

inline std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

inline Result run_shell(const std::string& cmd) { return run_command(cmd + " 2>&1"); }

inline std::string bapbench() { return std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench"; }
inline Result run_bapbench(const std::string& args) { return run_shell(quote(bapbench()) + " " + args); }

// The shared corpus (17 CMU trials and two BVH files): $BAPBENCH_SHARED_DATA, or shared/data beside
// the checkout (CI) or beside its parent (a worktree under wt/). Missing data fails the test.
inline std::filesystem::path shared_data_dir() {
  namespace fs = std::filesystem;
  if (const char* e = std::getenv("BAPBENCH_SHARED_DATA"); e && *e) return e;
  for (const fs::path& p : {source_dir().parent_path() / "shared" / "data",
                            source_dir().parent_path().parent_path() / "shared" / "data"})
    if (fs::is_directory(p / "cmu")) return p;
  FAIL("the shared corpus is missing: expected ../shared/data (with cmu/ and cmu-bvh/) beside the checkout, "
       "or BAPBENCH_SHARED_DATA");
  return {};
}

// A folder in CMU's layout (subjects/SS/SS_TT.amc beside SS.asf) plus a BVH folder.
inline std::filesystem::path cmu_layout(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = scratch_dir(name);
  auto put = [&](const std::string& from, const fs::path& to) {
    fs::create_directories((d / to).parent_path());
    fs::copy_file(data_file(from), d / to);
  };
  put("02.asf", "subjects/02/02.asf");
  put("02_03.amc", "subjects/02/02_03.amc");
  put("16.asf", "subjects/16/16.asf");
  put("16_05.amc", "subjects/16/16_05.amc");
  put("131.asf", "subjects/131/131.asf");
  put("131_01.amc", "subjects/131/131_01.amc");
  put("131_01.bvh", "bvh/131_01.bvh");
  return d;
}

// Frame 2's root line of an AMC file loses its numbers: a parse error at a known line.
inline void break_amc_frame2(const std::filesystem::path& amc) {
  std::string text = read_text_file(amc, 1 << 24);
  auto f2 = text.find("\n2\n");
  if (f2 == std::string::npos) f2 = text.find("\n2\r\n");  // CMU ships CRLF
  REQUIRE(f2 != std::string::npos);
  const auto root = text.find("root", f2);
  text.replace(root, text.find_first_of("\r\n", root) - root, "root x y z");
  std::ofstream(amc, std::ios::binary) << text;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  return nlohmann::json::parse(read_text_file(p, 1 << 26));
}

// A frontier's single-pose timings (sample_ns_per_pose…, sample_reps); sample_cost is the codec's text.
inline bool sample_timing_column(const std::string& col) { return col.rfind("sample_", 0) == 0 && col != "sample_cost"; }

// Timing columns differ between any two runs; everything else in the tables is deterministic.
inline bool timing_column(const std::string& table, const std::string& col) {
  if (table == "table3.csv")
    return !(col == "motion" || col == "clip" || col == "frames" || col == "fps" || col == "qcp_search_grid_points");
  // Source cells are legend codes (provenance.csv), numbered per run: compared through the legend, not here.
  if (col.size() >= 7 && col.compare(col.size() - 7, 7, "_source") == 0) return true;
  return col.find("decode") != std::string::npos || col == "load_before" || col == "load_after" || col == "online_cpus" ||
         sample_timing_column(col);
}

// Asserts that `merged` holds the single-process run `one`'s tables and figures, cell for cell in the
// deterministic columns (sizes, DEF, chosen QCPs, grids). Returns the number of cells compared.
inline std::size_t check_same_deterministic(const std::filesystem::path& one, const std::filesystem::path& merged) {
  namespace fs = std::filesystem;
  const auto mj1 = read_json(one / "machine.json"), mj2 = read_json(merged / "machine.json");
  REQUIRE(mj1["folders"] == mj2["folders"]);
  REQUIRE(mj1["data"].size() == mj2["data"].size());
  for (std::size_t i = 0; i < mj1["data"].size(); ++i) {
    INFO("data entry " << i);
    for (const char* k : {"clip", "motion", "path", "xxh64", "asf_xxh64", "index"})
      CHECK(mj1["data"][i][k] == mj2["data"][i][k]);
  }
  std::size_t cells = 0;
  for (const auto& f : mj1["folders"]) {
    const fs::path a = one / f.get<std::string>(), b = merged / f.get<std::string>();
    std::set<std::string> fa, fb;
    for (const auto& e : fs::directory_iterator(a))
      if (e.path().extension() == ".csv" && e.path().filename() != "samples.csv" && e.path().filename() != "provenance.csv") fa.insert(e.path().filename().string());
    for (const auto& e : fs::directory_iterator(b))
      if (e.path().extension() == ".csv" && e.path().filename() != "samples.csv" && e.path().filename() != "provenance.csv") fb.insert(e.path().filename().string());
    CHECK(fa == fb);
    for (const auto& name : fa) {
      if (!fb.count(name)) continue;
      INFO(f.get<std::string>() << "/" << name);
      const report::CsvTable ta = report::read_csv(a / name), tb = report::read_csv(b / name);
      REQUIRE(ta.header() == tb.header());
      REQUIRE(ta.rows().size() == tb.rows().size());
      for (std::size_t c = 0; c < ta.header().size(); ++c) {
        if (timing_column(name, ta.header()[c])) continue;
        for (std::size_t r = 0; r < ta.rows().size(); ++r) {
          INFO("row " << r + 1 << " column " << ta.header()[c]);
          CHECK(ta.rows()[r][c] == tb.rows()[r][c]);
          ++cells;
        }
      }
    }
  }
  return cells;
}

// Decode and encode timings of a frontier, and what is computed from them, differ between any two runs.
inline bool frontier_timing_column(const std::string& col) {
  return col.find("decode") != std::string::npos || col.find("encode") != std::string::npos ||
         col.rfind("client_mW_", 0) == 0 || sample_timing_column(col);
}

// Asserts that the frontier folder `merged` holds `one`'s frontier.csv and frontier_equal_error.csv
// cell for cell in the deterministic columns (bytes, errors, settings, Pareto flags, equal-error
// cells). Returns the number of cells compared and counts the pareto_max flags of each value.
struct FrontierCheck {
  std::size_t cells = 0, pareto_true = 0, pareto_false = 0;
};
inline FrontierCheck check_same_frontier(const std::filesystem::path& one, const std::filesystem::path& merged) {
  FrontierCheck f;
  for (const char* name : {"frontier.csv", "frontier_equal_error.csv"}) {
    INFO((merged / name).string());
    const auto a = report::read_csv(one / name), b = report::read_csv(merged / name);
    REQUIRE(a.header() == b.header());
    REQUIRE(a.rows().size() == b.rows().size());
    for (std::size_t c = 0; c < a.header().size(); ++c) {
      const std::string& col = a.header()[c];
      if (frontier_timing_column(col)) continue;
      for (std::size_t r = 0; r < a.rows().size(); ++r) {
        INFO("row " << r + 1 << " column " << col);
        CHECK(a.rows()[r][c] == b.rows()[r][c]);
        ++f.cells;
        if (col == "pareto_max") ++(a.rows()[r][c] == "true" ? f.pareto_true : f.pareto_false);
      }
    }
  }
  return f;
}

}  // namespace bap::test
