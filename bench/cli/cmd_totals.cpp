// bapbench totals: corpus.csv and corpus.md (reports/corpus_totals.h) from the points of finished frontier
// folders, a merged one or shards of one run, so that totals exist for any frontier, not only a merge.
#include <fmt/format.h>

#include <fstream>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "bench/cli/command.h"
#include "reports/corpus_totals.h"

namespace bap::cli {
namespace {
namespace fs = std::filesystem;

struct TotalsArgs {
  std::string out;
  std::vector<std::string> dirs;
  bool replace = false;
};

void run(const TotalsArgs& a) {
  check_output_folder(a.out, "OUT");
  std::vector<report::CorpusPoint> points;
  // (clip, fps, codec) in one folder only: folders may split a corpus by clips (shards) or by codecs
  // (a codec rerun after a change), never measure one codec on one clip twice.
  using Key = std::tuple<std::string, double, std::string>;
  std::set<Key> seen;
  std::set<std::pair<std::string, double>> clip_rates;
  for (const auto& d : a.dirs) {
    const fs::path dir = d, mj = dir / "machine.json", csv = dir / "frontier.csv";
    if (!fs::exists(mj) || !fs::exists(csv))
      throw InputError::whole_file((fs::exists(mj) ? csv : mj).string(), "missing: not a finished frontier folder");
    std::ifstream in(mj);
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError::whole_file(mj.string(), std::string("not JSON: ") + e.what());
    }
    if (m.contains("time_limit") && m["time_limit"].is_object() && m["time_limit"].value("cut_short", false))
      throw UsageError(fmt::format("{}: cut short by --time-limit, so its last clip may lack points; totals take finished "
                                   "frontier folders only", dir.string()));
    std::vector<report::CorpusPoint> mine = report::read_corpus_points(csv);
    std::set<Key> here;
    for (const auto& p : mine) here.insert({p.clip, p.fps, p.codec});
    std::size_t dropped = 0;
    for (const Key& k : here) {
      if (!seen.count(k)) continue;
      if (!a.replace)
        throw UsageError(fmt::format("{}: {} on clip {} at {} fps is in an earlier folder too (--replace: the later "
                                     "folder's points replace the earlier ones)",
                                     csv.string(), std::get<2>(k), std::get<0>(k), std::get<1>(k)));
      ++dropped;
    }
    if (dropped) {
      std::erase_if(points, [&](const report::CorpusPoint& p) { return here.count({p.clip, p.fps, p.codec}) > 0; });
      fmt::print("{}: replaces {} earlier (clip, rate, codec) sets\n", dir.string(), dropped);
    }
    for (auto& p : mine) {
      clip_rates.insert({p.clip, p.fps});
      points.push_back(std::move(p));
    }
    seen.insert(here.begin(), here.end());
  }
  fs::create_directories(a.out);
  remove_stale_temporaries(a.out);
  const auto totals = report::corpus_totals(points);
  report::write_corpus(a.out, totals, command_line());
  fmt::print("wrote {}/corpus.csv, corpus.md ({} points of {} clip-rates from {} folders)\n", a.out, points.size(),
             clip_rates.size(), a.dirs.size());
}

const Registration reg(
    "totals", "corpus totals (corpus.csv, corpus.md) from finished frontier folders: each codec's smallest setting meeting each target on each trial",
    [](CLI::App& sub) {
      auto a = std::make_shared<TotalsArgs>();
      sub.add_option("out", a->out, "folder to write corpus.csv and corpus.md into")->type_name("DIR")->required();
      sub.add_option("frontiers", a->dirs, "finished frontier folders (a merged run, or shards of one), each clip in one")
          ->type_name("DIR")
          ->required()
          ->expected(1, -1)
          ->check(existing_dir("FRONTIER_DIR"));
      sub.add_flag("--replace", a->replace,
                   "a later folder's points of a codec on a clip and rate replace an earlier folder's (a codec rerun "
                   "after a change); without it such an overlap is refused");
      sub.callback([a] { run(*a); });
    },
    56);

}  // namespace
}  // namespace bap::cli
