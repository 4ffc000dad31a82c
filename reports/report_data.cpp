// bapbench report: the page's data, read from run folders through the readers `compare` and `merge`
// use (run_manifest, compare_load, csv), never recomputing a figure the runs hold.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/spawn.h"
#include "reports/compare_load.h"
#include "reports/csv.h"
#include "reports/report.h"
#include "reports/run_manifest.h"
#include "reports/stats.h"

namespace bap::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kTables[] = {"table1", "table2", "table3"};
// frontier.csv's columns the page shows (the rest stay in the run folder).
constexpr const char* kFrontierColumns[] = {
    "clip", "motion", "fps", "codec", "settings", "bytes", "max_error_cm", "def_cm", "p99_cm", "rms_cm",
    "decode_cost_per_frame", "decode_cost_unit", "decode_cost_source", "sample_ns_per_pose", "sample_ns_source",
    "sample_cost", "pareto_max", "pareto_def"};
constexpr const char* kFrontierText[] = {"clip", "motion", "fps", "codec", "settings", "decode_cost_unit",
                                         "decode_cost_source", "sample_ns_source", "sample_cost"};

bool has_column(const CsvTable& t, const std::string& c) {
  return std::find(t.header().begin(), t.header().end(), c) != t.header().end();
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

json num_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// A summary statistic for the page, to 7 significant digits (it shows 4): JSON's 17 digits of a
// median would be a third of a 20-run page.
double sig7(double v) {
  if (v == 0 || !std::isfinite(v)) return v;
  return std::stod(fmt::format("{:.7g}", v));
}

json table_json(const CsvTable& t, const std::string& name, const std::string& file) {
  json rows = json::array();
  for (const auto& r : t.rows()) rows.push_back(r);
  return {{"name", name}, {"file", file}, {"header", t.header()}, {"rows", rows}, {"source_col", source_columns(t.header())}};
}

json provenance_json(const fs::path& file) {
  json p = json::object();
  if (!fs::exists(file)) return p;
  const CsvTable t = read_csv(file);
  for (const char* c : {"code", "kind", "text"})
    if (!has_column(t, c)) throw InputError::at_line(file.string(), 1, std::string("no column ") + c);
  for (std::size_t r = 0; r < t.rows().size(); ++r) p[t.at(r, "code")] = {t.at(r, "kind"), t.at(r, "text")};
  return p;
}

// frontier.csv (the page's columns, numbers as numbers) and frontier_equal_error.csv, with the decode cost
// of the points each equal-error cell was read from (its note names their settings).
json frontier_json(const fs::path& dir, const std::string& rel) {
  const fs::path fcsv = dir / "frontier.csv", ecsv = dir / "frontier_equal_error.csv";
  const CsvTable t = read_csv(fcsv);
  for (const char* c : kFrontierColumns)
    if (!has_column(t, c)) throw InputError::at_line(fcsv.string(), 1, std::string("no column ") + c);
  const std::set<std::string> text(std::begin(kFrontierText), std::end(kFrontierText));
  json rows = json::array();
  // Text cells as indices into `strings`: the same source and cost texts repeat on every row.
  json strings = json::array();
  std::map<std::string, std::size_t> string_at;
  auto intern = [&](const std::string& v) {
    const auto [it, added] = string_at.emplace(v, strings.size());
    if (added) strings.push_back(v);
    return it->second;
  };
  std::map<std::string, std::size_t> by_settings;  // clip|fps|codec|settings -> row
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    json row = json::array();
    for (const char* c : kFrontierColumns) {
      const std::string& v = t.at(r, c);
      if (text.count(c)) row.push_back(intern(v));
      else if (std::string(c).rfind("pareto_", 0) == 0) {
        if (v != "true" && v != "false")
          throw InputError::at_line(fcsv.string(), r + 2, fmt::format("{} '{}' is not true or false", c, v));
        row.push_back(v == "true");
      } else {
        const auto n = number(v);
        if (!n && !v.empty())
          throw InputError::at_line(fcsv.string(), r + 2, fmt::format("{} '{}' is not a number", c, v));
        row.push_back(num_or_null(n));
      }
    }
    by_settings[t.at(r, "clip") + "|" + t.at(r, "fps") + "|" + t.at(r, "codec") + "|" + t.at(r, "settings")] = r;
    rows.push_back(std::move(row));
  }
  json out = {{"path", rel}, {"file", (fs::path(rel) / "frontier.csv").string()},
              {"columns", std::vector<std::string>(std::begin(kFrontierColumns), std::end(kFrontierColumns))},
              {"text_columns", std::vector<std::string>(std::begin(kFrontierText), std::end(kFrontierText))},
              {"strings", strings}, {"rows", rows}, {"equal_error", nullptr}};
  if (!fs::exists(ecsv)) return out;
  const CsvTable e = read_csv(ecsv);
  for (const char* c : {"clip", "fps", "codec", "max_error_cm", "bytes", "note"})
    if (!has_column(e, c)) throw InputError::at_line(ecsv.string(), 1, std::string("no column ") + c);
  json erows = json::array();
  for (std::size_t r = 0; r < e.rows().size(); ++r) {
    const std::string note = e.at(r, "note");
    std::vector<std::string> settings;
    if (note.rfind("log-log between ", 0) == 0) {
      const std::string rest = note.substr(16);
      const auto k = rest.find(" and ");
      if (k != std::string::npos) settings = {rest.substr(0, k), rest.substr(k + 5)};
    } else if (note.rfind("at ", 0) == 0) {
      settings = {note.substr(3)};
    }
    json decode = json::array();
    for (const auto& s : settings) {
      const auto it = by_settings.find(e.at(r, "clip") + "|" + e.at(r, "fps") + "|" + e.at(r, "codec") + "|" + s);
      if (it == by_settings.end()) continue;
      decode.push_back({{"settings", s}, {"row", it->second}});
    }
    erows.push_back({{"clip", e.at(r, "clip")}, {"fps", e.at(r, "fps")}, {"codec", e.at(r, "codec")},
                     {"max_error_cm", num_or_null(number(e.at(r, "max_error_cm")))}, {"bytes", e.at(r, "bytes")},
                     {"note", note}, {"points", decode}});
  }
  out["equal_error"] = {{"file", (fs::path(rel) / "frontier_equal_error.csv").string()}, {"rows", erows}};
  return out;
}

std::string str_at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return {};
    p = &(*p)[k];
  }
  if (p->is_string()) return p->get<std::string>();
  if (p->is_null()) return {};
  return p->dump();
}

struct LoadedRun {
  fs::path dir;
  RunManifest manifest;
  std::optional<compare_load::Run> cells;  // tables runs: samples per cell
};

json summary_json(const compare_load::CellData& d) {
  const stats::Summary s = stats::summarize(d.samples);
  json j = {{"n", s.n}, {"median", s.n ? json(sig7(s.median)) : (d.median ? json(sig7(*d.median)) : json(nullptr))}};
  if (s.n) {
    j["min"] = sig7(s.min);
    j["max"] = sig7(s.max);
  }
  if (s.median_ci95_low) j["lo"] = sig7(*s.median_ci95_low), j["hi"] = sig7(*s.median_ci95_high);
  return j;
}

bool timed_measure(const std::string& m) { return m.rfind("decode_", 0) == 0 || m.rfind("probe_", 0) == 0; }

// Every decode (and speed probe) cell of a run, as fn(folder, folder data, key, cell data, cell id).
template <class Fn>
void for_each_timed_cell(const compare_load::Run& r, Fn fn) {
  for (const auto& folder : r.folders) {
    const auto& f = r.folder.at(folder);
    for (const auto& key : f.order) {
      if (!timed_measure(key.measure)) continue;
      const auto& d = f.cells.at(key);
      fn(folder, f, key, d, folder + "|" + key.clip + "|" + key.codec + "|" + key.measure + "|" + d.unit);
    }
  }
}

std::string canonical_or(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal().string() : c.string();
}

// The run a path names, as compare wrote it (as typed): by canonical path, else by unique folder name.
int match_run(const std::string& path, const fs::path& relative_to, const std::vector<LoadedRun>& runs) {
  if (path.empty()) return -1;
  std::vector<std::string> tries = {canonical_or(path)};
  if (fs::path(path).is_relative()) tries.push_back(canonical_or(relative_to / path));
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (const auto& t : tries)
      if (canonical_or(runs[i].dir) == t) return static_cast<int>(i);
  int found = -1;
  const std::string name = fs::path(path).lexically_normal().filename().string();
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].dir.lexically_normal().filename().string() == name) {
      if (found >= 0) return -1;
      found = static_cast<int>(i);
    }
  return found;
}

// compare.csv rows or compare JSON cells, as one list of objects.
std::vector<json> read_compare(const fs::path& file) {
  std::vector<json> out;
  const std::string text = read_text_file(file, kDefaultMaxFileBytes);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      throw InputError::whole_file(file.string(), std::string("not valid JSON: ") + e.what());
    }
    if (!j.contains("cells") || !j["cells"].is_array()) throw InputError::whole_file(file.string(), "has no cells array");
    for (json c : j["cells"]) {
      if (!c.is_object()) throw InputError::whole_file(file.string(), "a cell is not an object");
      if (!c.contains("run_a")) c["run_a"] = j.value("run_a", std::string());
      out.push_back(std::move(c));
    }
    return out;
  }
  const CsvTable t = parse_csv(text, file.string());
  for (const char* c : {"folder", "clip", "codec", "measure", "verdict", "run_a", "run_b"})
    if (!has_column(t, c)) throw InputError::at_line(file.string(), 1, std::string("no column ") + c);
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    json c = json::object();
    for (std::size_t k = 0; k < t.header().size(); ++k) {
      const std::string& v = t.rows()[r][k];
      const auto n = number(v);
      c[t.header()[k]] = n && t.header()[k] != "clip" ? json(*n) : json(v);
    }
    out.push_back(std::move(c));
  }
  return out;
}

double jnum(const json& c, const char* k) {
  if (!c.contains(k) || !c[k].is_number()) return NAN;
  return c[k].get<double>();
}

json machines_json(const std::vector<LoadedRun>& runs, const std::vector<fs::path>& compares) {
  // Cell -> per run summary; in order of first appearance.
  std::vector<std::string> order;
  std::map<std::string, json> cells;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].cells) continue;
    for_each_timed_cell(*runs[i].cells, [&](const std::string& folder, const compare_load::Folder& f,
                                            const compare_load::CellKey& key, const compare_load::CellData& d,
                                            const std::string& id) {
      if (!cells.count(id)) {
        order.push_back(id);
        const auto m = f.motion_of.find(key.clip);
        cells[id] = {{"folder", folder}, {"clip", key.clip}, {"motion", m == f.motion_of.end() ? "" : m->second},
                     {"codec", key.codec}, {"measure", key.measure}, {"unit", d.unit}, {"runs", json::array()},
                     {"compare", json::array()}};
      }
      json s = summary_json(d);
      s["run"] = i;
      s["meter"] = d.meter;
      cells[id]["runs"].push_back(std::move(s));
    });
  }
  json files = json::array();
  for (const auto& file : compares) {
    const std::vector<json> rows = read_compare(file);
    const fs::path base = file.parent_path();
    std::size_t matched = 0;
    for (const json& c : rows) {
      const std::string prefix = c.value("folder", std::string()) + "|" + c.value("clip", std::string()) + "|" +
                                 c.value("codec", std::string()) + "|" + c.value("measure", std::string()) + "|";
      const bool adjusted = c.value("basis", std::string()) == "adjusted";
      json v = {{"file", file.string()},
                {"run_a", match_run(c.value("run_a", std::string()), base, runs)},
                {"run_b", match_run(c.value("run_b", std::string()), base, runs)},
                {"a", c.value("run_a", std::string())}, {"b", c.value("run_b", std::string())},
                {"verdict", c.value("verdict", std::string())}, {"basis", c.value("basis", std::string())},
                {"note", c.value("note", std::string())}};
      for (auto [to, from] : {std::pair{"ratio", adjusted ? "adjusted_ratio" : "ratio"},
                              std::pair{"lo", adjusted ? "adjusted_ci_low" : "ratio_ci_low"},
                              std::pair{"hi", adjusted ? "adjusted_ci_high" : "ratio_ci_high"}}) {
        const double x = jnum(c, from);
        v[to] = std::isfinite(x) ? json(x) : json(nullptr);
      }
      for (auto& [id, cell] : cells)
        if (id.rfind(prefix, 0) == 0) {
          cell["compare"].push_back(v);
          ++matched;
          break;
        }
    }
    files.push_back({{"file", file.string()}, {"rows", rows.size()}, {"matched", matched}});
  }
  json out = {{"cells", json::array()}, {"compare_files", files}};
  for (const auto& id : order) out["cells"].push_back(std::move(cells[id]));
  return out;
}

std::string commit_label(const std::string& c) { return c.size() > 12 && c != "unknown" ? c.substr(0, 12) : c; }

json commits_json(const std::vector<LoadedRun>& runs, const std::vector<std::string>& commit_order,
                  const ChangePointOptions& cpo) {
  std::map<std::string, std::size_t> position;
  for (std::size_t i = 0; i < commit_order.size(); ++i) position[commit_order[i]] = i;
  // Per CPU type (a series never mixes machines), in order of first appearance.
  std::vector<std::string> cpus;
  std::map<std::string, std::vector<std::size_t>> runs_of;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].cells) continue;
    const std::string k = runs[i].manifest.cpu_key();
    if (!runs_of.count(k)) cpus.push_back(k);
    runs_of[k].push_back(i);
  }
  json groups = json::array();
  for (const auto& key : cpus) {
    // The commits this CPU type ran, in commit order.
    std::vector<std::string> commits;
    for (std::size_t i : runs_of[key]) {
      const std::string& c = runs[i].manifest.git_commit;
      if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
    }
    std::sort(commits.begin(), commits.end(), [&](const auto& a, const auto& b) { return position.at(a) < position.at(b); });
    std::map<std::string, std::size_t> at;
    json cj = json::array();
    for (std::size_t k = 0; k < commits.size(); ++k) {
      at[commits[k]] = k;
      json ids = json::array();
      for (std::size_t i : runs_of[key])
        if (runs[i].manifest.git_commit == commits[k]) ids.push_back(i);
      cj.push_back({{"commit", commits[k]}, {"label", commit_label(commits[k])}, {"runs", ids}});
    }
    json g = {{"cpu", runs[runs_of[key].front()].manifest.cpu_label()}, {"cpu_key", key}, {"commits", cj},
              {"cells", json::array()}};
    if (commits.size() >= 2) {
      // Cell -> per commit pooled samples.
      std::vector<std::string> order;
      std::map<std::string, std::vector<std::vector<double>>> samples;
      std::map<std::string, std::vector<std::size_t>> nruns;
      std::map<std::string, json> meta;
      for (std::size_t i : runs_of[key]) {
        const std::size_t k = at[runs[i].manifest.git_commit];
        for_each_timed_cell(*runs[i].cells, [&](const std::string& folder, const compare_load::Folder&,
                                                const compare_load::CellKey& ck, const compare_load::CellData& d,
                                                const std::string& id) {
          if (!samples.count(id)) {
            order.push_back(id);
            samples[id].resize(commits.size());
            nruns[id].assign(commits.size(), 0);
            meta[id] = {{"folder", folder}, {"clip", ck.clip}, {"codec", ck.codec}, {"measure", ck.measure}, {"unit", d.unit}};
          }
          auto& dst = samples[id][k];
          if (!d.samples.empty()) dst.insert(dst.end(), d.samples.begin(), d.samples.end());
          else if (d.median) dst.push_back(*d.median);  // a run made before samples.csv: its median
          ++nruns[id][k];
        });
      }
      for (const auto& id : order) {
        json cell = meta[id];
        json points = json::array();
        std::vector<std::vector<double>> groups_present;
        std::vector<std::size_t> commit_of;
        for (std::size_t k = 0; k < commits.size(); ++k) {
          const auto& v = samples[id][k];
          if (v.empty()) continue;
          const stats::Summary s = stats::summarize(v);
          json p = {{"c", k}, {"n", s.n}, {"runs", nruns[id][k]}, {"median", sig7(s.median)}, {"min", sig7(s.min)},
                    {"max", sig7(s.max)}};
          if (s.median_ci95_low) p["lo"] = sig7(*s.median_ci95_low), p["hi"] = sig7(*s.median_ci95_high);
          points.push_back(std::move(p));
          groups_present.push_back(v);
          commit_of.push_back(k);
        }
        json cps = json::array();
        ChangePointOptions logs = cpo;  // costs per frame: positive, and their steps are ratios
        logs.log_scale = std::all_of(groups_present.begin(), groups_present.end(), [](const auto& v) {
          return std::all_of(v.begin(), v.end(), [](double x) { return x > 0; });
        });
        for (const ChangePoint& cp : e_divisive(groups_present, logs))
          cps.push_back({{"c", commit_of[cp.group]}, {"commit", commits[commit_of[cp.group]]},
                         {"after", commits[commit_of[cp.group - 1]]}, {"p", cp.p_value}, {"q", sig7(cp.q)},
                         {"ratio", sig7(cp.ratio)}, {"median_before", sig7(cp.median_before)},
                         {"median_after", sig7(cp.median_after)},
                         {"below_floor", cp.below_floor}});
        cell["points"] = std::move(points);
        cell["change_points"] = std::move(cps);
        g["cells"].push_back(std::move(cell));
      }
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

json profiles_json(const std::vector<std::pair<std::string, fs::path>>& profiles, const std::vector<std::string>& order) {
  json out = {{"commits", json::array()}, {"series", json::array()}, {"files", json::array()}};
  if (profiles.empty()) return out;
  std::vector<std::string> commits;
  for (const auto& [c, f] : profiles)
    if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
  std::map<std::string, std::size_t> position;
  for (std::size_t i = 0; i < order.size(); ++i) position[order[i]] = i;
  std::stable_sort(commits.begin(), commits.end(), [&](const auto& a, const auto& b) {
    const auto pa = position.find(a), pb = position.find(b);
    return (pa == position.end() ? order.size() : pa->second) < (pb == position.end() ? order.size() : pb->second);
  });
  std::vector<std::string> keys;
  std::map<std::string, json> series;
  for (const auto& [commit, file] : profiles) {
    const CsvTable t = read_csv(file);
    for (const char* c : {"codec", "clip", "instructions_per_frame"})
      if (!has_column(t, c)) throw InputError::at_line(file.string(), 1, std::string("no column ") + c);
    const std::size_t k = static_cast<std::size_t>(std::find(commits.begin(), commits.end(), commit) - commits.begin());
    for (std::size_t r = 0; r < t.rows().size(); ++r) {
      const std::string id = t.at(r, "clip") + "|" + t.at(r, "codec");
      const auto v = number(t.at(r, "instructions_per_frame"));
      if (!v) throw InputError::at_line(file.string(), r + 2, "instructions_per_frame '" + t.at(r, "instructions_per_frame") + "' is not a number");
      if (!series.count(id)) {
        keys.push_back(id);
        series[id] = {{"clip", t.at(r, "clip")}, {"codec", t.at(r, "codec")}, {"values", json::array()}};
        for (std::size_t i = 0; i < commits.size(); ++i) series[id]["values"].push_back(nullptr);
      }
      series[id]["values"][k] = *v;
      if (has_column(t, "instructions_source")) series[id]["source"] = t.at(r, "instructions_source");
    }
    out["files"].push_back({{"commit", commit}, {"file", file.string()}});
  }
  for (const auto& c : commits) out["commits"].push_back({{"commit", c}, {"label", commit_label(c)}});
  for (const auto& id : keys) out["series"].push_back(std::move(series[id]));
  return out;
}

}  // namespace

std::vector<int> source_columns(const std::vector<std::string>& header) {
  const std::string suffix = "_source";
  std::vector<int> out(header.size(), -1);
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) continue;
    std::size_t best = 0;
    for (std::size_t s = 0; s < header.size(); ++s) {
      const std::string& src = header[s];
      if (src.size() <= suffix.size() || src.compare(src.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      const std::string stem = src.substr(0, src.size() - suffix.size());
      const bool prefix = name == stem || (name.size() > stem.size() && name.compare(0, stem.size(), stem) == 0 &&
                                           name[stem.size()] == '_');
      if (prefix && stem.size() > best) best = stem.size(), out[c] = static_cast<int>(s);
    }
    if (out[c] >= 0) continue;
    // A table-wide source ("energy_source" of table1's mpeg4_energy_mJ_128kbps): its stem as whole
    // '_'-separated words inside the name.
    for (std::size_t s = 0; s < header.size(); ++s) {
      const std::string& src = header[s];
      if (src.size() <= suffix.size() || src.compare(src.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      std::string word(1, '_'), padded(1, '_');  // (built by append: GCC 12's -Wrestrict misfires on "_" + s + "_")
      word.append(src, 0, src.size() - suffix.size()).push_back('_');
      padded.append(name).push_back('_');
      if (padded.find(word) != std::string::npos && word.size() - 2 > best)
        best = word.size() - 2, out[c] = static_cast<int>(s);
    }
  }
  return out;
}

std::vector<std::string> order_commits(const std::vector<std::string>& commits, const fs::path& repo) {
  const std::string list = capture_output({"git", "-C", repo.string(), "rev-list", "--topo-order", "--reverse", "--all"});
  if (list.empty()) throw UsageError(fmt::format("--git {}: not a git repository with commits (git rev-list failed)", repo.string()));
  std::map<std::string, std::size_t> at;
  std::size_t i = 0, start = 0;
  while (start < list.size()) {
    auto end = list.find('\n', start);
    if (end == std::string::npos) end = list.size();
    at[list.substr(start, end - start)] = i++;
    start = end + 1;
  }
  auto rank = [&](const std::string& c) {
    const bool dirty = c.size() > 6 && c.compare(c.size() - 6, 6, "-dirty") == 0;
    const auto it = at.find(dirty ? c.substr(0, c.size() - 6) : c);
    if (it == at.end())
      throw UsageError(fmt::format("--git {}: commit {} is not in its history", repo.string(), c));
    return 2 * it->second + (dirty ? 1 : 0);
  };
  std::vector<std::string> out = commits;
  for (const auto& c : out) (void)rank(c);
  std::stable_sort(out.begin(), out.end(), [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  return out;
}

json report_data(const ReportOptions& o) {
  if (o.runs.empty()) throw UsageError("report: no run folders given");
  std::vector<LoadedRun> runs;
  for (const auto& dir : o.runs) {
    LoadedRun r{dir, read_manifest(dir, "`bapbench tables` or `bapbench frontier`"), std::nullopt};
    if (!r.manifest.folders.empty()) r.cells = compare_load::load_run(dir);
    else if (!fs::exists(dir / "frontier.csv"))
      throw InputError::whole_file((dir / "machine.json").string(),
                                   "lists no result folders, and there is no frontier.csv beside it: not a tables or frontier run");
    runs.push_back(std::move(r));
  }

  std::vector<std::string> commits;
  for (const auto& r : runs)
    if (std::find(commits.begin(), commits.end(), r.manifest.git_commit) == commits.end()) commits.push_back(r.manifest.git_commit);
  std::string order_source = "the order the runs were given in";
  if (o.git) {
    std::vector<std::string> all = commits;
    for (const auto& [c, f] : o.profiles)
      if (std::find(all.begin(), all.end(), c) == all.end()) all.push_back(c);
    commits = order_commits(all, *o.git);
    order_source = fmt::format("the history of {} (git rev-list --topo-order)", o.git->string());
  } else {
    for (const auto& [c, f] : o.profiles)
      if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
  }

  json jr = json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    json folders = json::array();
    json frontiers = json::array();
    for (const auto& name : r.manifest.folders) {
      json tables = json::array();
      for (const char* t : kTables) {
        const fs::path file = r.dir / name / (std::string(t) + ".csv");
        if (fs::exists(file)) tables.push_back(table_json(read_csv(file), t, (fs::path(name) / (std::string(t) + ".csv")).string()));
      }
      folders.push_back({{"name", name}, {"tables", tables}, {"provenance", provenance_json(r.dir / name / "provenance.csv")}});
      if (fs::exists(r.dir / name / "frontier" / "frontier.csv"))
        frontiers.push_back(frontier_json(r.dir / name / "frontier", (fs::path(name) / "frontier").string()));
    }
    if (fs::exists(r.dir / "frontier.csv")) frontiers.push_back(frontier_json(r.dir, "."));
    jr.push_back({{"id", i},
                  {"dir", r.dir.string()},
                  {"name", r.dir.lexically_normal().filename().string().empty() ? r.dir.string()
                                                                               : r.dir.lexically_normal().filename().string()},
                  {"kind", r.manifest.folders.empty() ? "frontier" : "tables"},
                  {"cpu", r.manifest.cpu_label()},
                  {"cpu_key", r.manifest.cpu_key()},
                  {"commit", r.manifest.git_commit},
                  {"commit_label", commit_label(r.manifest.git_commit)},
                  {"date", r.manifest.date},
                  {"command", r.manifest.command},
                  {"compiler", str_at(r.manifest.build, {"compiler"})},
                  {"kernel", str_at(r.manifest.machine, {"kernel"})},
                  {"machine", r.manifest.to_json()},
                  {"folders", folders},
                  {"frontiers", frontiers}});
  }

  json commit_list = json::array();
  for (const auto& c : commits) commit_list.push_back({{"commit", c}, {"label", commit_label(c)}});
  const ChangePointOptions& cp = o.change_points;
  return {{"generator", {{"version", o.bapbench_version}, {"commit", o.bapbench_commit}, {"command", o.command}}},
          {"commit_order", {{"source", order_source}, {"commits", commit_list}}},
          {"change_point_method",
           {{"name", "E-divisive means (Matteson & James 2014), hierarchical, as MongoDB's and Apache Otava's"},
            {"alpha", cp.alpha}, {"permutations", cp.permutations}, {"max_p", cp.max_p},
            {"min_magnitude", cp.min_magnitude}, {"max_samples_per_group", cp.max_samples_per_group}, {"log_scale", true},
            {"max_samples_total", cp.max_samples_total}}},
          {"runs", jr},
          {"machines", machines_json(runs, o.compares)},
          {"commits", commits_json(runs, commits, cp)},
          {"profiles", profiles_json(o.profiles, commits)}};
}

fs::path write_report(const fs::path& dir, const ReportOptions& options) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw IoError(dir.string(), "exists and is not a folder");
  const fs::path out = dir / "index.html";
  if (!options.force && fs::exists(out, ec)) {
    const std::string head = read_text_file(out, kDefaultMaxFileBytes).substr(0, 1024);
    if (head.find("<meta name=\"generator\" content=\"bapbench report\">") == std::string::npos)
      throw UsageError(out.string() + ": exists and is not a bapbench report; pass --force to replace it");
  }
  const json data = report_data(options);
  const std::string page = report_html(data);
  fs::create_directories(dir);
  write_file_atomic(out, page);
  return out;
}

}  // namespace bap::report
