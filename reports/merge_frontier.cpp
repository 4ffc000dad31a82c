// bapbench merge of frontier folders: the points of each shard's clips back into one frontier.
#include <fmt/format.h>

#include <algorithm>
#include <set>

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
  const auto points_csv = each("frontier.csv"), cells_csv = each("frontier_equal_error.csv"), docs = each("frontier.json");
  fs::create_directories(out);
  remove_stale_temporaries(out);
  MergedFrontier r;
  r.point_count = write_rows_by_clip(out / "frontier.csv", points_csv, index);
  r.cell_count = write_rows_by_clip(out / "frontier_equal_error.csv", cells_csv, index);
  const json rest = write_json_by_clip(out / "frontier.json", docs, index, {"meta"}, 1, [&](json& d) {
    if (!d.contains("meta") || !d["meta"].is_object()) d["meta"] = json::object();
    d["meta"]["merged"] = merged;
  });
  r.corpus = write_corpus_totals(out, rest["meta"].value("command", std::string()));

  // The summary's counts in one pass over the merged points, holding none of them.
  const fs::path csv = out / "frontier.csv";
  std::set<std::string> seen;
  for_each_csv_batch(csv, 4096, [&](const CsvTable& t, std::size_t first) {
    CsvRow c{t, csv, 0, first};
    for (c.row = 0; c.row < t.rows().size(); ++c.row) {
      if (seen.insert(c.text("clip")).second) r.clips.push_back(c.text("clip"));
      const double fps = c.number("fps");
      if (std::find(r.rates.begin(), r.rates.end(), fps) == r.rates.end()) r.rates.push_back(fps);
      const std::string& codec = c.text("codec");
      auto it = std::find_if(r.codec_points.begin(), r.codec_points.end(), [&](const auto& e) { return e.first == codec; });
      if (it == r.codec_points.end()) r.codec_points.push_back({codec, 1});
      else ++it->second;
      if (c.flag("pareto_max")) ++r.pareto_count;
    }
  });
  if (r.clips.size() <= kMergeListedClips) {
    r.points = read_frontier_points(csv);
    r.table = read_equal_error_table(out / "frontier_equal_error.csv");
  }
  if (plots) r.pictures = plot_frontier(out, r.clips, commit);
  return r;
}

std::string merged_frontier_markdown(const MergedFrontier& fr, const std::vector<std::string>& pictures,
                                     const std::string& heading) {
  if (fr.clips.size() <= kMergeListedClips) return frontier_markdown(fr.points, fr.table, pictures, heading);
  std::string rates, codecs;
  for (double f : fr.rates) rates += (rates.empty() ? "" : ", ") + format_number(f, 3);
  for (const auto& [codec, n] : fr.codec_points) codecs += fmt::format("{}{} ({})", codecs.empty() ? "" : ", ", codec, n);
  std::string s = fmt::format("## {}\n\n", heading);
  s += fmt::format("{} clips at {} fps: {} points, {} of them on their clip's Pareto set on max error; points per codec: "
                   "{}. The equal-error table has {} cells.\n\n",
                   fr.clips.size(), rates, fr.point_count, fr.pareto_count, codecs, fr.cell_count);
  s += fmt::format("Too many clips to list each one's table here (more than {}): `frontier.csv` has every point, "
                   "`frontier_equal_error.csv` each codec's bytes at equal max joint error per clip{}.\n\n",
                   kMergeListedClips,
                   fr.corpus ? ", and `corpus.md` the totals over the corpus at each error target" : "");
  if (pictures.empty()) return s;
  for (const auto& p : pictures) s += fmt::format("![{}]({})\n", p, p);
  return s + "\n";
}

}  // namespace bap::report
