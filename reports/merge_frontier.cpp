// bapbench merge of frontier folders: the points of each shard's clips back into one frontier.
#include <fmt/format.h>

#include <algorithm>

#include "codecs/common/atomic_file.h"
#include "codecs/common/error.h"
#include "reports/frontier.h"
#include "reports/merge.h"

namespace bap::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One array of frontier.json ("points", "equal_max_error") of every part, in corpus order.
json merged_array(const std::vector<std::pair<fs::path, json>>& docs, const char* key,
                  const std::map<std::string, std::size_t>& index) {
  std::vector<std::pair<std::size_t, const json*>> rows;
  for (const auto& [file, doc] : docs) {
    if (!doc.contains(key) || !doc[key].is_array())
      throw InputError::whole_file(file.string(), std::string("has no '") + key + "' array");
    for (const auto& e : doc[key]) {
      if (!e.is_object() || !e.contains("clip") || !e["clip"].is_string())
        throw InputError::whole_file(file.string(), std::string("an entry of '") + key + "' has no clip");
      const auto it = index.find(e["clip"].get<std::string>());
      if (it == index.end())
        throw InputError::whole_file(file.string(), "clip '" + e["clip"].get<std::string>() +
                                                        "' is not in the shards' machine.json data");
      rows.push_back({it->second, &e});
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  json out = json::array();
  for (const auto& r : rows) out.push_back(*r.second);
  return out;
}

}  // namespace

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
  std::vector<std::pair<fs::path, json>> docs;
  for (const auto& f : each("frontier.json")) {
    try {
      docs.push_back({f, json::parse(read_text_file(f, 1 << 28))});
    } catch (const json::exception& e) {
      throw InputError::whole_file(f.string(), std::string("not valid JSON: ") + e.what());
    }
    if (!docs.back().second.is_object()) throw InputError::whole_file(f.string(), "is not a JSON object");
  }
  json doc;
  const json& first = docs.front().second;
  doc["meta"] = first.contains("meta") && first["meta"].is_object() ? first["meta"] : json::object();
  doc["meta"]["merged"] = merged;
  doc["points"] = merged_array(docs, "points", index);
  doc["equal_max_error"] = merged_array(docs, "equal_max_error", index);
  points.write(out / "frontier.csv");
  cells.write(out / "frontier_equal_error.csv");
  write_file_atomic(out / "frontier.json", doc.dump(1) + "\n");

  MergedFrontier r;
  r.points = read_frontier_points(out / "frontier.csv");
  r.table = read_equal_error_table(out / "frontier_equal_error.csv");
  for (const auto& p : r.points)
    if (std::find(r.clips.begin(), r.clips.end(), p.clip) == r.clips.end()) r.clips.push_back(p.clip);
  if (plots) r.pictures = plot_frontier(out, r.clips, commit);
  return r;
}

}  // namespace bap::report
