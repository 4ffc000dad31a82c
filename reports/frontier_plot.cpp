// The frontier's pictures (scripts/plot-frontier) and its CSVs read back for a merge.
#include <fmt/format.h>

#include <cctype>
#include <cmath>

#include "base/error.h"
#include "base/resources.h"
#include "base/spawn.h"
#include "reports/csv.h"
#include "reports/frontier.h"

namespace bap::report {
namespace fs = std::filesystem;

std::vector<std::string> plot_frontier(const fs::path& dir, const std::vector<std::string>& clips,
                                       const std::string& commit) {
  const std::string script = resource_path("scripts/plot-frontier").string();
  SpawnOptions so;
  so.out = SpawnOptions::Stream::to_stderr;
  const SpawnResult r = spawn({script, dir.string(), "--commit", commit}, so);
  if (!r.error.empty()) throw IoError(script, "cannot start: " + r.error);
  if (r.exit_code != 0)
    throw IoError(script, r.signaled ? fmt::format("killed by signal {}", r.exit_code - 128)
                                     : fmt::format("exited with status {} on {}", r.exit_code, dir.string()));
  std::vector<std::string> pictures;
  for (const auto& clip : clips)
    for (const char* kind : {"size", "cost", "energy"}) {
      std::string safe;  // the script's file-name rule
      for (char ch : clip) safe += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.') ? ch : '_';
      const std::string rel = fmt::format("frontier_{}_{}.png", safe, kind);
      if (fs::exists(dir / rel)) pictures.push_back(rel);
    }
  return pictures;
}

std::vector<FrontierPoint> read_frontier_points(const fs::path& frontier_csv) {
  const CsvTable t = read_csv(frontier_csv);
  std::vector<FrontierPoint> out;
  CsvRow r{t, frontier_csv};
  for (r.row = 0; r.row < t.rows().size(); ++r.row) {
    FrontierPoint p;
    p.clip = r.text("clip");
    p.motion = r.text("motion");
    p.fps = r.number("fps");
    p.frames = r.count("frames");
    p.codec = r.text("codec");
    p.settings = r.text("settings");
    p.params = r.text("params");
    p.bytes = r.count("bytes");
    p.max_error_cm = r.number("max_error_cm");
    p.def_cm = r.number("def_cm");
    p.p99_cm = r.number("p99_cm");
    p.rms_cm = r.number("rms_cm");
    p.pareto_max = r.flag("pareto_max");
    p.pareto_def = r.flag("pareto_def");
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<EqualErrorCell> read_equal_error_table(const fs::path& equal_error_csv) {
  const CsvTable t = read_csv(equal_error_csv);
  std::vector<EqualErrorCell> out;
  CsvRow r{t, equal_error_csv};
  for (r.row = 0; r.row < t.rows().size(); ++r.row) {
    EqualErrorCell c;
    c.clip = r.text("clip");
    c.codec = r.text("codec");
    c.fps = r.number("fps");
    c.error_cm = r.number("max_error_cm");
    if (!r.text("bytes").empty()) c.bytes = r.number("bytes");
    c.note = r.text("note");
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace bap::report
