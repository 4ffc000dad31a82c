#include "bench/runner/run_record.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "energy/clock.h"
#include "reports/csv.h"

namespace bap::bench {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i <= s.size()) {
    auto j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

void print_skipped(const std::string& error) { fmt::print(stderr, "bapbench: {} (skipped: --keep-going)\n", error); }

ClipSelection select_run_clips(const std::filesystem::path& data, const std::string& clips,
                                      const std::string& shard, bool keep_going,
                                      const std::optional<LengthUnit>& length_unit) {
  const Shard s = parse_shard(shard);  // a bad --shard is refused before the corpus is read
  ClipSelection sel = select_clips(data, split_list(clips), s, keep_going, length_unit);
  for (const auto& sk : sel.corpus.skipped) print_skipped(sk.error);
  return sel;
}

nlohmann::json table_rows_json(const std::filesystem::path& out, const std::vector<std::string>& folders) {
  auto typed = [](const std::string& t) -> nlohmann::json {
    if (t.empty()) return nullptr;
    if (t == "true" || t == "false") return t == "true";
    char* end = nullptr;
    const double d = std::strtod(t.c_str(), &end);
    if (end == t.c_str() + t.size() && std::isfinite(d)) return d;
    return t;
  };
  nlohmann::json j = nlohmann::json::object();
  for (const auto& folder : folders)
    for (const char* table : {"table1", "table2", "table3"}) {
      const std::filesystem::path csv = out / folder / (std::string(table) + ".csv");
      std::error_code ec;
      if (!std::filesystem::exists(csv, ec)) continue;
      const report::CsvTable t = report::read_csv(csv);
      nlohmann::json rows = nlohmann::json::array();
      for (const auto& r : t.rows()) {
        nlohmann::json row = nlohmann::json::object();
        for (std::size_t c = 0; c < t.header().size() && c < r.size(); ++c) row[t.header()[c]] = typed(r[c]);
        rows.push_back(std::move(row));
      }
      j[folder][table] = std::move(rows);
    }
  return j;
}

void record_selection(report::RunManifest& m, const ClipSelection& sel, const std::set<std::string>& failed,
                      const std::vector<SkippedFile>& skipped, bool keep_going) {
  m.data.clear();
  for (const auto& s : sel.clips) {
    if (failed.count(s.clip)) continue;
    const std::size_t index = sel.corpus_index.at(s.clip);
    nlohmann::json d = {{"clip", s.clip}, {"motion", s.motion}, {"file", s.file.filename().string()},
                        {"xxh64", file_xxh64(s.file)}, {"source_fps", s.source_fps},
                        {"path", s.path}, {"index", index}};
    d["asf"] = s.asf.empty() ? "" : s.asf.filename().string();
    d["asf_xxh64"] = s.asf.empty() ? "" : file_xxh64(s.asf);
    if (s.bvh())  // BVH stores no unit: say whether it was stated or assumed
      d["length_unit"] = s.length_unit ? nlohmann::json{{"name", s.length_unit->name},
                                                         {"metres_per_unit", s.length_unit->metres_per_unit},
                                                         {"origin", "stated (--length-unit)"}}
                                       : nlohmann::json{{"name", "inch/0.45"}, {"metres_per_unit", 0.0254 / 0.45},
                                                        {"origin", "assumed (BVH stores no unit; CMU's conversions)"}};
    m.data.push_back({s.clip, index, std::move(d)});
  }
  m.skipped.clear();
  for (const auto& s : skipped) m.skipped.push_back({s.path, s.error});
  m.keep_going = keep_going;
  // What a merge checks besides the options: the corpus the shards were cut from.
  m.corpus = report::ManifestCorpus{corpus_fingerprint(sel.corpus), sel.corpus.clips.size(), sel.corpus.source};
  m.shard = report::ManifestShard{sel.shard.k, sel.shard.n, sel.clips.size(),
                                  "floor(xxh64(relative path) * n / 2^64) = k - 1", std::nullopt};
}

MeterRecord meter_record(const Runner& runner, bool counters_requested) {
  MeterRecord r;
  nlohmann::json counters = nlohmann::json::array();
  for (const auto& e : runner.counter_events()) {
    counters.push_back({{"event", e.name}, {"available", e.opened}, {"unit", e.unit}, {"why", e.reason}});
    r.lines.push_back(e.opened ? fmt::format("perf:{}: available ({})", e.name, e.unit)
                               : fmt::format("perf:{}: unavailable: {}", e.name, e.reason));
  }
  if (!counters_requested) r.lines.push_back("perf counters: not requested (--meters)");
  r.lines.push_back("RAPL energy: " + runner.rapl_status());
  r.lines.push_back("hwmon energy: " + runner.hwmon_status());
  r.lines.push_back("battery energy: " + runner.battery_status());
  r.lines.push_back(tsc_supported() ? tsc_calibration().label() : "TSC / generic timer: unavailable");
  r.lines.push_back("steady_clock: available (wall time)");
  r.lines.push_back(fmt::format("decode CPU time: {} (decode cost in ns where perf cycles are unavailable)",
                                runner.cpu_time_meter() == "task-clock" ? "perf task-clock" : "CLOCK_THREAD_CPUTIME_ID"));
  r.json = {{"counters", counters},
            {"rapl", runner.rapl_status()},
            {"rapl_available", runner.rapl_available()},
            {"hwmon", runner.hwmon_status()},
            {"battery", runner.battery_status()},
            {"energy_window_s", runner.options().energy_window_s},
            {"energy_window_pairs", runner.options().energy_window_pairs},
            {"tsc", tsc_supported() ? tsc_calibration().label() : "unavailable"},
            {"clock", "steady_clock"}};
  return r;
}

nlohmann::json cpu_model_record(const CpuProfileChoice& choice) {
  if (!choice.profile) return {{"name", "unavailable: " + choice.why_unavailable}};
  nlohmann::json m = report::profile_record(choice.profile->file);
  m["name"] = choice.profile->name;
  m["nJ_per_cycle"] = choice.profile->nJ_per_cycle;
  m["derivation"] = choice.profile->derivation;
  m["chosen"] = choice.rule;
  return m;
}

}  // namespace bap::bench
