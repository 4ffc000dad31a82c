// bapbench merge of frontier folders: the points of each shard's clips back into one frontier.
#include <fmt/format.h>

#include <algorithm>

#include "base/atomic_file.h"
#include "base/error.h"
#include "reports/corpus_totals.h"
#include "reports/frontier.h"
#include "reports/merge.h"

namespace bap::report {
namespace fs = std::filesystem;
using nlohmann::json;

MergedFrontier merge_frontier(const fs::path& out, const std::vector<fs::path>& parts,
                              const std::map<std::string, std::size_t>& index, const json& merged, bool plots,
                              const std::string& commit) {
  if (parts.empty()) throw UsageError("merge_frontier needs at least one folder");
  auto each = [&](const char* name) {
    std::vector<fs::path> files;
    for (const auto& p : parts) {
      if (!fs::exists(p / name)) throw InputError::whole_file((p / name).string(), "missing: not a finished frontier folder");
      files.push_back(p / name);
    }
    return files;
  };
  fs::create_directories(out);
  remove_stale_temporaries(out);
  const CsvTable points = merge_rows_by_clip(each("frontier.csv"), index);
  const CsvTable cells = merge_rows_by_clip(each("frontier_equal_error.csv"), index);
  json doc = merge_json_by_clip(each("frontier.json"), index, {"meta"});
  if (!doc.contains("meta") || !doc["meta"].is_object()) doc["meta"] = json::object();
  doc["meta"]["merged"] = merged;
  points.write(out / "frontier.csv");
  cells.write(out / "frontier_equal_error.csv");
  write_file_atomic(out / "frontier.json", doc.dump(1) + "\n");

  MergedFrontier r;
  write_corpus_totals(out, doc["meta"].value("command", std::string()));
  r.points = read_frontier_points(out / "frontier.csv");
  r.table = read_equal_error_table(out / "frontier_equal_error.csv");
  for (const auto& p : r.points)
    if (std::find(r.clips.begin(), r.clips.end(), p.clip) == r.clips.end()) r.clips.push_back(p.clip);
  if (plots) r.pictures = plot_frontier(out, r.clips, commit);
  return r;
}

}  // namespace bap::report
