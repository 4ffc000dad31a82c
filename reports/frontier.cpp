#include "reports/frontier.h"

#include <fmt/format.h>

#include <tuple>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "base/atomic_file.h"
#include "reports/csv.h"

namespace bap::report {

std::optional<double> FrontierPoint::client_mW(std::size_t i) const {
  if (i >= wnic.size() || !decode_energy_per_frame.value || duration_s <= 0) return std::nullopt;
  const double decode_mJ = *decode_energy_per_frame.value * 1e3 * static_cast<double>(frames);
  return (wnic[i].energy_mJ + decode_mJ) / duration_s;
}

void mark_pareto(std::vector<FrontierPoint>& points) {
  auto dominated = [](double b1, double e1, double b2, double e2) {  // is (b1, e1) dominated by (b2, e2)?
    return b2 <= b1 && e2 <= e1 && (b2 < b1 || e2 < e1);
  };
  for (auto& p : points) {
    p.pareto_max = p.pareto_def = true;
    for (const auto& q : points) {
      if (q.clip != p.clip || q.fps != p.fps) continue;
      const auto pb = static_cast<double>(p.bytes), qb = static_cast<double>(q.bytes);
      if (dominated(pb, p.max_error_cm, qb, q.max_error_cm)) p.pareto_max = false;
      if (dominated(pb, p.def_cm, qb, q.def_cm)) p.pareto_def = false;
    }
  }
}

std::vector<EqualErrorCell> equal_error_table(const std::vector<FrontierPoint>& points,
                                              const std::vector<double>& levels_cm) {
  // Per (clip, codec) in first-seen order: the codec's own Pareto points by max error.
  using Key = std::tuple<std::string, double, std::string>;  // clip, fps, codec
  std::vector<Key> keys;
  std::map<Key, std::vector<const FrontierPoint*>> by;
  for (const auto& p : points) {
    Key k{p.clip, p.fps, p.codec};
    if (!by.count(k)) keys.push_back(k);
    by[k].push_back(&p);
  }
  std::vector<EqualErrorCell> out;
  for (const auto& k : keys) {
    std::vector<const FrontierPoint*> v = by[k];
    std::sort(v.begin(), v.end(), [](auto* a, auto* b) {
      return a->max_error_cm != b->max_error_cm ? a->max_error_cm < b->max_error_cm : a->bytes < b->bytes;
    });
    std::vector<const FrontierPoint*> front;  // errors increasing, bytes strictly decreasing
    for (auto* p : v)
      if (p->max_error_cm > 0 && (front.empty() || p->bytes < front.back()->bytes)) front.push_back(p);
    for (double e : levels_cm) {
      EqualErrorCell c{std::get<0>(k), std::get<2>(k), std::get<1>(k), e, std::nullopt, ""};
      if (front.empty()) {
        c.note = "no point with a positive max error";
      } else if (e < front.front()->max_error_cm) {
        c.note = fmt::format("below its smallest max error ({:.4g} cm at {})", front.front()->max_error_cm,
                             front.front()->settings);
      } else if (e > front.back()->max_error_cm) {
        c.note = fmt::format("above its largest max error ({:.4g} cm at {})", front.back()->max_error_cm,
                             front.back()->settings);
      } else {
        std::size_t i = 0;
        while (i + 1 < front.size() && front[i + 1]->max_error_cm <= e) ++i;
        const FrontierPoint* a = front[i];
        if (a->max_error_cm == e || i + 1 == front.size()) {
          c.bytes = static_cast<double>(a->bytes);
          c.note = "at " + a->settings;
        } else {
          const FrontierPoint* b = front[i + 1];
          const double t = (std::log(e) - std::log(a->max_error_cm)) / (std::log(b->max_error_cm) - std::log(a->max_error_cm));
          c.bytes = std::exp(std::log(static_cast<double>(a->bytes)) +
                             t * (std::log(static_cast<double>(b->bytes)) - std::log(static_cast<double>(a->bytes))));
          c.note = fmt::format("log-log between {} and {}", a->settings, b->settings);
        }
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

namespace {
std::string g(double v) { return fmt::format("{:.6g}", v); }
std::string opt(const std::optional<double>& v) { return v ? g(*v) : std::string(); }
std::string bw_label(const std::vector<FrontierPoint>& pts, std::size_t i) {
  for (const auto& p : pts)
    if (i < p.wnic.size()) return p.wnic[i].bandwidth_label;
  return std::to_string(i);
}
std::size_t bandwidths(const std::vector<FrontierPoint>& pts) {
  std::size_t n = 0;
  for (const auto& p : pts) n = std::max(n, p.wnic.size());
  return n;
}
}  // namespace

std::vector<std::string> frontier_csv_header() {
  return {"clip", "motion", "fps", "frames", "codec", "settings", "params", "bytes", "max_error_cm", "def_cm", "p99_cm",
          "rms_cm", "decode_cost_per_frame", "decode_cost_unit", "decode_cost_source", "decode_cycles_per_frame",
          "decode_cycles_source", "decode_ns_per_frame", "decode_ns_per_frame_min",
          "decode_ns_per_frame_max", "decode_ns_source", "decode_reps", "decode_instructions_per_frame",
          "decode_instructions_source", "encode_ms", "encode_ms_min", "encode_reps", "encode_source",
          "decode_cpu_ns_per_frame", "decode_cpu_ns_per_frame_min", "decode_cpu_ns_per_frame_max", "decode_cpu_ns_source",
          "sample_ns_per_pose", "sample_ns_per_pose_min", "sample_ns_per_pose_max", "sample_reps", "sample_ns_source",
          "sample_cost"};
}

FrontierTexts frontier_texts(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& table) {
  FrontierTexts out;
  const std::size_t nb = bandwidths(points);
  std::vector<std::string> header = frontier_csv_header();
  for (std::size_t i = 0; i < nb; ++i) header.push_back("wnic_energy_mJ_" + bw_label(points, i));
  header.push_back("wnic_source");
  header.push_back("decode_energy_mJ");
  header.push_back("decode_energy_source");
  for (const char* m : {"hwmon", "battery"})
    for (const char* c : {"_decode_energy_mJ", "_decode_energy_uncertainty_mJ", "_decode_energy_source"})
      header.push_back(std::string(m) + c);
  for (std::size_t i = 0; i < nb; ++i) header.push_back("client_mW_" + bw_label(points, i));
  header.push_back("pareto_max");
  header.push_back("pareto_def");
  for (const char* c : {"raw_float_bytes", "error_joints_n", "mean_error_cm", "vp_max_error_cm", "vp_p99_cm", "vp_mean_cm", "vp_samples_n"})
    header.push_back(c);  // appended: readers go by name
  CsvTable t(header);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& p : points) {
    const bool inst_cg = p.callgrind_instructions_per_frame.value.has_value();
    const Measurement& inst = inst_cg ? p.callgrind_instructions_per_frame : p.instructions_per_frame;
    std::optional<double> dec_mJ;
    if (p.decode_energy_per_frame.value) dec_mJ = *p.decode_energy_per_frame.value * 1e3 * static_cast<double>(p.frames);
    t.cell(p.clip).cell(p.motion).cell(g(p.fps)).cell_int(static_cast<long long>(p.frames)).cell(p.codec).cell(p.settings);
    t.cell(p.params).cell_int(static_cast<long long>(p.bytes)).cell(g(p.max_error_cm)).cell(g(p.def_cm)).cell(g(p.p99_cm));
    t.cell(g(p.rms_cm)).cell(opt(p.cost_per_frame.value)).cell(p.cost_per_frame.unit).cell(p.cost_per_frame.provenance.label());
    t.cell(opt(p.cycles_per_frame.value)).cell(p.cycles_per_frame.provenance.label());
    t.cell(g(p.ns_per_frame_median)).cell(g(p.ns_per_frame_min)).cell(g(p.ns_per_frame_max));
    t.cell("measured by steady_clock (median of the runner's repetitions)").cell_int(static_cast<long long>(p.decode_reps));
    t.cell(opt(inst.value)).cell(inst.provenance.label());
    t.cell(g(p.encode_ms_median)).cell(g(p.encode_ms_min)).cell_int(static_cast<long long>(p.encode_reps));
    t.cell("measured by steady_clock (median)");
    t.cell(opt(p.cpu_ns_per_frame.value)).cell(g(p.cpu_ns_per_frame_min)).cell(g(p.cpu_ns_per_frame_max));
    t.cell(p.cpu_ns_per_frame.provenance.label());
    t.cell(opt(p.sample_ns_per_pose.value)).cell(g(p.sample_ns_min)).cell(g(p.sample_ns_max));
    t.cell_int(static_cast<long long>(p.sample_reps)).cell(p.sample_ns_per_pose.provenance.label()).cell(p.sample_cost);
    nlohmann::json wj = nlohmann::json::array();
    for (std::size_t i = 0; i < nb; ++i) {
      t.cell(i < p.wnic.size() ? g(p.wnic[i].energy_mJ) : std::string());
      if (i < p.wnic.size())
        wj.push_back({{"bandwidth", p.wnic[i].bandwidth_label}, {"energy_mJ", p.wnic[i].energy_mJ},
                      {"realtime", p.wnic[i].realtime}, {"source", p.wnic[i].source}});
    }
    t.cell(p.wnic.empty() ? std::string() : p.wnic.front().source);
    t.cell(opt(dec_mJ)).cell(p.decode_energy_per_frame.provenance.label());
    nlohmann::json whole = nlohmann::json::object();
    for (auto [name, e, u] : {std::tuple{"hwmon", &p.hwmon_energy_per_frame, &p.hwmon_uncertainty_per_frame},
                              std::tuple{"battery", &p.battery_energy_per_frame, &p.battery_uncertainty_per_frame}}) {
      const double frames = static_cast<double>(p.frames);
      std::optional<double> mJ, u_mJ;
      if (e->value) mJ = *e->value * 1e3 * frames;
      if (e->value && *u) u_mJ = **u * 1e3 * frames;
      t.cell(opt(mJ)).cell(opt(u_mJ)).cell(e->provenance.label());
      whole[name] = {{"value", mJ ? nlohmann::json(*mJ) : nlohmann::json(nullptr)},
                     {"uncertainty", u_mJ ? nlohmann::json(*u_mJ) : nlohmann::json(nullptr)},
                     {"source", e->provenance.label()}};
    }
    nlohmann::json cj = nlohmann::json::object();
    for (std::size_t i = 0; i < nb; ++i) {
      t.cell(opt(p.client_mW(i)));
      if (auto v = p.client_mW(i)) cj[bw_label(points, i)] = *v;
    }
    t.cell_bool(p.pareto_max).cell_bool(p.pareto_def);
    t.cell_int(static_cast<long long>(p.raw_bytes)).cell_int(static_cast<long long>(p.error_joints)).cell(g(p.mean_error_cm));
    t.cell(g(p.vp_max_error_cm)).cell(g(p.vp_p99_cm)).cell(g(p.vp_mean_cm)).cell_int(static_cast<long long>(p.vp_samples));
    t.end_row();
    auto m = [](const Measurement& x) {
      nlohmann::json j = {{"source", x.provenance.label()}};
      j["value"] = x.value ? nlohmann::json(*x.value) : nlohmann::json(nullptr);
      return j;
    };
    rows.push_back({{"clip", p.clip}, {"motion", p.motion}, {"fps", p.fps}, {"frames", p.frames}, {"codec", p.codec},
                    {"settings", p.settings}, {"params", p.params}, {"bytes", p.bytes}, {"max_error_cm", p.max_error_cm},
                    {"def_cm", p.def_cm}, {"p99_cm", p.p99_cm}, {"rms_cm", p.rms_cm},
                    {"decode_cost_per_frame", m(p.cost_per_frame)}, {"decode_cost_unit", p.cost_per_frame.unit},
                    {"decode_cycles_per_frame", m(p.cycles_per_frame)},
                    {"decode_ns_per_frame", {{"median", p.ns_per_frame_median}, {"min", p.ns_per_frame_min},
                                             {"max", p.ns_per_frame_max}, {"reps", p.decode_reps},
                                             {"source", "measured by steady_clock"}}},
                    {"decode_instructions_per_frame", m(inst)},
                    {"encode_ms", {{"median", p.encode_ms_median}, {"min", p.encode_ms_min}, {"reps", p.encode_reps},
                                   {"source", "measured by steady_clock"}}},
                    {"decode_cpu_ns_per_frame", m(p.cpu_ns_per_frame)},
                    {"sample_ns_per_pose", m(p.sample_ns_per_pose)},
                    {"sample_ns_per_pose_spread", {{"min", p.sample_ns_min}, {"max", p.sample_ns_max}, {"reps", p.sample_reps}}},
                    {"sample_cost", p.sample_cost},
                    {"wnic", wj}, {"decode_energy_mJ", m(p.decode_energy_per_frame)}, {"client_mW", cj},
                    {"pareto_max", p.pareto_max}, {"pareto_def", p.pareto_def}});
    if (dec_mJ) rows.back()["decode_energy_mJ"]["value"] = *dec_mJ;
    rows.back()["whole_machine_decode_energy_mJ"] = whole;
    rows.back()["raw_float_bytes"] = p.raw_bytes;
    rows.back()["error_joints_n"] = p.error_joints;
    rows.back()["mean_error_cm"] = p.mean_error_cm;
    rows.back()["virtual_points_3cm"] = {{"max_error_cm", p.vp_max_error_cm}, {"p99_cm", p.vp_p99_cm},
                                         {"mean_cm", p.vp_mean_cm}, {"samples_n", p.vp_samples}};
  }
  out.csv = t.to_string();
  for (const auto& row : rows) out.point_json.push_back(row.dump(1));
  CsvTable e({"clip", "fps", "codec", "max_error_cm", "bytes", "note"});
  for (const auto& c : table) {
    e.cell(c.clip).cell(g(c.fps)).cell(c.codec).cell(g(c.error_cm)).cell(c.bytes ? fmt::format("{:.0f}", *c.bytes) : std::string()).cell(c.note);
    e.end_row();
    out.cell_json.push_back(nlohmann::json{{"clip", c.clip}, {"fps", c.fps}, {"codec", c.codec}, {"max_error_cm", c.error_cm},
                                           {"bytes", c.bytes ? nlohmann::json(*c.bytes) : nlohmann::json(nullptr)},
                                           {"note", c.note}}.dump(1));
  }
  out.equal_error_csv = e.to_string();
  return out;
}

void write_frontier(const std::filesystem::path& dir, const std::vector<FrontierPoint>& points,
                    const std::vector<EqualErrorCell>& table, const std::string& meta_json_text) {
  FrontierWriter w(dir);
  w.add(points, table);
  w.finish(meta_json_text);
}

std::string frontier_markdown(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& table,
                              const std::vector<std::string>& pictures, const std::string& heading) {
  std::string s = fmt::format("## {}\n\n", heading);
  std::set<std::string> pareto_codecs;
  std::vector<std::pair<std::string, double>> clips;  // (clip, fps), as first seen
  for (const auto& p : points)
    if (std::find(clips.begin(), clips.end(), std::make_pair(p.clip, p.fps)) == clips.end()) clips.push_back({p.clip, p.fps});
  const bool rates = std::any_of(points.begin(), points.end(), [&](const auto& p) { return p.fps != points.front().fps; });
  s += "Bytes of each codec at equal max joint error E, log–log interpolated between the codec's own Pareto "
       "points (empty: E is outside the codec's range; never extrapolated). `frontier.csv` has every point.\n\n";
  std::vector<double> levels;
  for (const auto& c : table)
    if (std::find(levels.begin(), levels.end(), c.error_cm) == levels.end()) levels.push_back(c.error_cm);
  for (const auto& [clip, fps] : clips) {
    std::set<std::string> on_front;
    for (const auto& p : points)
      if (p.clip == clip && p.fps == fps && p.pareto_max) on_front.insert(p.codec);
    std::string fl;
    for (const auto& c : on_front) fl += (fl.empty() ? "" : ", ") + c;
    const std::string name = rates ? fmt::format("{} at {} fps", clip, g(fps)) : clip;
    s += fmt::format("**{}** (Pareto set on max error: {})\n\n| codec |", name, fl);
    for (double e : levels) s += fmt::format(" {} cm |", g(e));
    s += "\n|---|";
    for (std::size_t i = 0; i < levels.size(); ++i) s += "---:|";
    s += "\n";
    std::vector<std::string> codecs;
    for (const auto& c : table)
      if (c.clip == clip && c.fps == fps && std::find(codecs.begin(), codecs.end(), c.codec) == codecs.end())
        codecs.push_back(c.codec);
    for (const auto& codec : codecs) {
      s += "| " + codec + " |";
      for (double e : levels)
        for (const auto& c : table)
          if (c.clip == clip && c.fps == fps && c.codec == codec && c.error_cm == e) s += c.bytes ? fmt::format(" {:.0f} |", *c.bytes) : " – |";
      s += "\n";
    }
    s += "\n";
  }
  for (const auto& p : pictures) s += fmt::format("![{}]({})\n", p, p);
  return s + "\n";
}

}  // namespace bap::report
