#pragma once
// bapbench report: one offline HTML page over many run folders (`tables` or `frontier` runs): Tables
// 1–3 with each cell's provenance, the frontier per clip and rate, the runs of several machines side
// by side (with `compare`/`duet` verdicts), the runs of several commits in commit order with their
// change points (E-divisive, reports/change_points.h) and callgrind counts, and every machine.json.
// The data is gathered here (report_data.cpp); report_html.cpp puts it in the page with the inline
// JS and CSS of reports/report_page.{js,css}.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/change_points.h"

namespace bap::report {

struct ReportOptions {
  std::vector<std::filesystem::path> runs;
  // compare.csv or compare JSON (`compare --json`), or a duet's result in the same columns: shown beside
  // the cells of the runs they name.
  std::vector<std::filesystem::path> compares;
  // `profile` results (profile.csv) and the commit each was made at.
  std::vector<std::pair<std::string, std::filesystem::path>> profiles;
  // Commits in the order of this repository's history (git rev-list --topo-order); without it, in the
  // order the runs are given.
  std::optional<std::filesystem::path> git;
  ChangePointOptions change_points;
  bool force = false;  // overwrite an index.html that is not a bapbench report
  std::string command, bapbench_version, bapbench_commit;
};

// For each column of a table header, the index of the `*_source` column that says where its cells
// come from: the one whose stem ("mpeg4_decode_cost" of "mpeg4_decode_cost_source") is the longest
// prefix of the column's name, else whose stem stands as whole words inside it ("energy_source" for
// "mpeg4_energy_mJ_128kbps"); -1 where none is (a deterministic figure: bytes, DEF, a QCP) and for
// the source columns themselves.
std::vector<int> source_columns(const std::vector<std::string>& header);

// The commits of `commits` ordered by `git -C repo rev-list --topo-order --reverse --all` (a "-dirty"
// commit right after its base). UsageError naming a commit that is not in that history.
std::vector<std::string> order_commits(const std::vector<std::string>& commits, const std::filesystem::path& repo);

// Reads every run and given file and returns the page's data. IoError for a folder that does not
// exist; InputError naming the file for a folder without machine.json (not a run) or a malformed
// file; UsageError for a commit outside --git's history.
nlohmann::json report_data(const ReportOptions& options);

// The whole page: the data (as JSON in a <script type="application/json">), the JS and the CSS inline.
std::string report_html(const nlohmann::json& data);

// Writes <dir>/index.html (temporary file, fsync, rename); creates `dir` when missing. Refuses
// (UsageError) to replace an index.html that is not a bapbench report unless options.force. Returns its path.
std::filesystem::path write_report(const std::filesystem::path& dir, const ReportOptions& options);

}  // namespace bap::report
