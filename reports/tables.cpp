#include "reports/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "base/atomic_file.h"
#include "reports/stats.h"
#include "reports/legend.h"

namespace bap::report {

std::string speed_probe_measure(const std::string& decode_measure) {
  const std::string prefix = "decode_", suffix = "_per_frame";
  if (!decode_measure.starts_with(prefix) || !decode_measure.ends_with(suffix) ||
      decode_measure.size() <= prefix.size() + suffix.size())
    return "";
  return "probe_" + decode_measure.substr(prefix.size(), decode_measure.size() - prefix.size() - suffix.size()) +
         "_per_pass";
}
namespace {

// The paper's three links.
const std::vector<std::string>& bandwidth_labels() {
  static const std::vector<std::string> l = {"128kbps", "1Mbps", "4Mbps"};
  return l;
}

const WnicFigure* wnic_at(const StreamFigures& s, const std::string& label) {
  for (const auto& w : s.wnic)
    if (w.bandwidth_label == label) return &w;
  return nullptr;
}

std::optional<double> quotient(std::optional<double> a, std::optional<double> b) {
  if (!a || !b || *b == 0) return std::nullopt;
  return *a / *b;
}

// A measurement as value + source cells: the value is empty exactly when unavailable.
void measurement_cells(CsvTable& t, const Measurement& m, double scale, int precision) {
  t.cell(m.value ? std::optional<double>(*m.value * scale) : std::nullopt, precision);
  t.cell(m.provenance.label());
}

// The statistics of one measure's samples: <measure>_n, _min, _median, _mean, _mad, _cv (and _ci95,
// the median's 95 % half-width, where asked).
const char* const kStatSuffixes[] = {"_n", "_min", "_median", "_mean", "_mad", "_cv"};

// `has_min_median`: the table already has <measure>_min and _median (Table 3's timings), so only
// _n, _mean, _mad, _cv are added.
void stat_header(std::vector<std::string>& h, const std::string& measure, bool ci, bool has_min_median = false) {
  for (const char* s : kStatSuffixes)
    if (!has_min_median || (std::string(s) != "_min" && std::string(s) != "_median")) h.push_back(measure + s);
  if (ci) h.push_back(measure + "_ci95");
}

void stat_cells(CsvTable& t, const std::vector<double>* v, bool ci, int precision, bool has_min_median = false) {
  const std::size_t cells = std::size(kStatSuffixes) - (has_min_median ? 2 : 0) + (ci ? 1 : 0);
  if (!v || v->empty()) {
    for (std::size_t k = 0; k < cells; ++k) t.cell(std::string());
    return;
  }
  const stats::Summary s = stats::summarize(*v);
  t.cell_int(static_cast<long long>(s.n));
  if (!has_min_median) t.cell(s.min, precision).cell(s.median, precision);
  t.cell(s.mean, precision).cell(s.mad, precision).cell(s.cv, 4);
  if (ci) t.cell(s.median_ci95_half, precision);
}

const std::vector<double>* samples_of(const DecodeCost& d, const std::string& measure) {
  const SampleSeries* s = d.series(measure);
  return s ? &s->values : nullptr;
}

void decode_header(std::vector<std::string>& h, const std::string& p) {
  const std::string d = p + "_decode_";
  for (const char* c : {"cost_per_frame", "cost_source", "cost_unit", "cost_meter"}) h.push_back(d + c);
  stat_header(h, d + "cost_per_frame", true);
  for (const char* c : {"cost_stop", "cycles_per_frame", "cycles_source", "cycles_running_min", "instructions_per_frame",
                        "instructions_source", "cpu_ns_per_frame", "cpu_ns_source"})
    h.push_back(d + c);
  stat_header(h, d + "cpu_ns_per_frame", false);
  h.push_back(d + "ns_per_frame");  // wall time (steady_clock)
  h.push_back(d + "ns_source");
  stat_header(h, d + "ns_per_frame", false);
  for (const char* c : {"tsc_ticks_per_frame", "tsc_source", "energy_uJ_per_frame", "energy_source", "energy_warnings",
                        "hwmon_energy_uJ_per_frame", "hwmon_energy_uncertainty_uJ", "hwmon_energy_source",
                        "battery_energy_uJ_per_frame", "battery_energy_uncertainty_uJ", "battery_energy_source",
                        "ns_per_value", "reps", "calls_per_rep", "warmup_reps", "warmed", "search_steps_per_value",
                        "read_bytes_per_frame", "written_bytes_per_frame", "table_bytes_read_per_frame",
                        "bytes_per_frame", "traffic_source"})
    h.push_back(d + c);
  for (const char* c : {"bus_mw_energy_mJ", "bus_cm_energy_mJ", "bus_mg_energy_mJ", "bus_energy_mJ", "bus_energy_source"})
    h.push_back(p + "_" + c);
}

void decode_cells(CsvTable& t, const DecodeCost& d) {
  measurement_cells(t, d.cost_per_frame, 1.0, 3);
  t.cell(d.cost_per_frame.value ? d.cost_unit : std::string()).cell(d.cost_per_frame.value ? d.cost_meter : std::string());
  stat_cells(t, samples_of(d, d.cost_measure), true, 2);
  t.cell(d.stop);
  measurement_cells(t, d.cycles_per_frame, 1.0, 1);
  t.cell(d.cycles_per_frame.value ? std::optional<double>(d.cycles_running_min) : std::nullopt, 4);
  measurement_cells(t, d.instructions_per_frame, 1.0, 1);
  measurement_cells(t, d.cpu_ns_per_frame, 1.0, 3);
  stat_cells(t, samples_of(d, "decode_cpu_ns_per_frame"), false, 2);
  measurement_cells(t, d.ns_per_frame, 1.0, 3);
  stat_cells(t, samples_of(d, "decode_wall_ns_per_frame"), false, 2);
  measurement_cells(t, d.tsc_per_frame, 1.0, 1);
  measurement_cells(t, d.energy_per_frame_J, 1e6, 4);
  std::string warnings;
  for (const auto& w : d.warnings) warnings += (warnings.empty() ? "" : "; ") + w;
  t.cell(warnings);
  // The whole-machine meters beside RAPL's figure: value, ± bound, source.
  for (const WindowEnergyFigure* w : {&d.hwmon_energy, &d.battery_energy}) {
    t.cell(w->per_frame_J.value ? std::optional<double>(*w->per_frame_J.value * 1e6) : std::nullopt, 4);
    t.cell(w->per_frame_J.value && w->uncertainty_J ? std::optional<double>(*w->uncertainty_J * 1e6) : std::nullopt, 4);
    t.cell(w->per_frame_J.provenance.label());
  }
  const bool timed = d.reps > 0 && d.ns_per_frame.value && d.values_per_call && d.frames_per_call;
  t.cell(timed ? std::optional<double>(*d.ns_per_frame.value * static_cast<double>(d.frames_per_call) /
                                       static_cast<double>(d.values_per_call))
               : std::nullopt,
         3);
  t.cell_int(static_cast<long long>(d.reps)).cell_int(static_cast<long long>(d.calls_per_rep));
  t.cell_int(static_cast<long long>(d.warmup_reps)).cell_bool(d.warmed);
  const auto& tr = d.traffic;
  auto per_frame = [&](auto count) { return tr ? std::optional<double>(tr->per_frame(count(*tr))) : std::nullopt; };
  t.cell(tr ? tr->per_symbol(tr->search_steps) : std::nullopt, 3);
  t.cell(per_frame([](const DecodeTraffic& x) { return x.bytes_read(); }), 1);
  t.cell(per_frame([](const DecodeTraffic& x) { return x.bytes_written(); }), 1);
  t.cell(per_frame([](const DecodeTraffic& x) { return x.table_bytes_read; }), 1);
  t.cell(per_frame([](const DecodeTraffic& x) { return x.bytes_read() + x.bytes_written(); }), 1).cell(d.traffic_source);
  // bus energies: mw, cm, mg, total (modeled), one source
  for (std::size_t k = 0; k < 4; ++k) t.cell(k < d.bus.size() ? d.bus[k].value : std::nullopt, 6);
  t.cell(d.bus.empty() ? std::string("unavailable:not decoded in this run") : d.bus.back().provenance.label());
}

void put(CsvTable& t, const TableCell& c) {
  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) t.cell(std::string());
        else if constexpr (std::is_same_v<V, bool>) t.cell_bool(v);
        else if constexpr (std::is_same_v<V, long long>) t.cell_int(v);
        else if constexpr (std::is_same_v<V, TableCell::Real>) t.cell(v.value, v.precision);
        else t.cell(v);
      },
      c.value);
}

void id_cells(CsvTable& t, const ClipStudy& c) {
  t.cell(c.motion).cell(c.clip).cell_int(static_cast<long long>(c.frames)).cell(c.fps, 3);
}

// The rows every clip has, in order (the first clip's): the tables' columns follow them.
std::vector<const StudyStream*> layout(const std::vector<ClipStudy>& clips, bool StudyStream::*in) {
  std::vector<const StudyStream*> out;
  if (clips.empty()) return out;
  for (const auto& s : clips.front().streams)
    if (s.*in) out.push_back(&s);
  for (const auto& c : clips) {
    std::size_t k = 0;
    for (const auto& s : c.streams)
      if (s.*in && (k >= out.size() || out[k++]->label != s.label))
        throw std::logic_error("clip " + c.clip + " has other study rows than " + clips.front().clip);
  }
  return out;
}

const StudyStream& stream_of(const ClipStudy& c, const StudyStream* like) {
  const StudyStream* s = c.find(like->label);
  if (!s) throw std::logic_error("clip " + c.clip + " has no study row " + like->label);
  return *s;
}

// Decode cost a over b, only between figures of one meter and unit.
std::optional<double> cost_ratio(const DecodeCost& a, const DecodeCost& b) {
  if (a.cost_meter != b.cost_meter || a.cost_unit != b.cost_unit) return std::nullopt;
  return quotient(a.cost_per_frame.value, b.cost_per_frame.value);
}

// The cells the rows name alone (grid_points, nd_step), by name, in first-clip order.
std::vector<std::string> shared_names(const std::vector<ClipStudy>& clips, std::vector<NamedCell> ClipStudy::*cells) {
  std::vector<std::string> names;
  if (!clips.empty())
    for (const auto& n : clips.front().*cells) names.push_back(n.name);
  return names;
}

void shared_cells(CsvTable& t, const ClipStudy& c, std::vector<NamedCell> ClipStudy::*cells,
                  const std::vector<std::string>& names) {
  for (const auto& name : names) {
    const NamedCell* found = nullptr;
    for (const auto& n : c.*cells)
      if (n.name == name) found = &n;
    put(t, found ? found->cell : TableCell::empty());
  }
}

}  // namespace

// "fdf=6 nd=135 bits=8 packed=false": a row's settings as summary.md shows them.
std::string settings_text(const StudyStream& r) {
  std::string out;
  for (const auto& n : r.settings) {
    std::string v;
    std::visit(
        [&](const auto& x) {
          using V = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<V, bool>) v = x ? "true" : "false";
          else if constexpr (std::is_same_v<V, long long>) v = std::to_string(x);
          else if constexpr (std::is_same_v<V, TableCell::Real>) v = format_number(x.value, 6);
          else if constexpr (std::is_same_v<V, std::string>) v = x;
        },
        n.cell.value);
    if (!v.empty()) out += (out.empty() ? "" : " ") + n.name + "=" + v;
  }
  return out;
}

std::string StudyStream::prefix() const {
  std::string p = label;
  for (char& ch : p)
    if (ch == '-') ch = '_';
  return p;
}

const StudyStream* ClipStudy::budget() const {
  for (const auto& s : streams)
    if (s.budget) return &s;
  return nullptr;
}
const StudyStream* ClipStudy::find(const std::string& label) const {
  for (const auto& s : streams)
    if (s.label == label) return &s;
  return nullptr;
}
StudyStream* ClipStudy::find(const std::string& label) {
  for (auto& s : streams)
    if (s.label == label) return &s;
  return nullptr;
}
std::vector<const DecodeCost*> ClipStudy::decode_costs() const {
  std::vector<const DecodeCost*> out;
  for (const auto& s : streams)
    if (s.table2) out.push_back(&s.decode);
  return out;
}

CsvTable build_table1(const std::vector<ClipStudy>& clips) {
  const auto rows = layout(clips, &StudyStream::table1);
  const StudyStream* budget = nullptr;
  for (const auto* r : rows)
    if (r->budget) budget = r;
  std::vector<std::string> h = {"motion", "clip", "frames", "fps", "duration_s", "raw_bytes"};
  for (const char* c : {"bytes", "compression_ratio", "def_units", "def_cm"})
    for (const auto* r : rows) h.push_back(r->prefix() + "_" + c);
  for (const auto& bw : bandwidth_labels()) {
    for (const auto* r : rows) h.push_back(fmt::format("{}_energy_mJ_{}", r->prefix(), bw));
    if (budget)
      for (const auto* r : rows)
        if (r != budget) h.push_back(fmt::format("{}_over_{}_energy_{}", r->prefix(), budget->prefix(), bw));
    h.push_back("realtime_" + bw);
  }
  h.push_back("energy_source");
  for (const auto* r : rows) h.push_back(r->prefix() + "_params");
  CsvTable t(h);
  for (const auto& c : clips) {
    const double raw = static_cast<double>(c.raw_bytes);
    t.cell(c.motion).cell(c.clip).cell_int(static_cast<long long>(c.frames)).cell(c.fps, 3).cell(c.duration_s, 4);
    t.cell_int(static_cast<long long>(c.raw_bytes));
    std::vector<const StreamFigures*> s;
    for (const auto* r : rows) s.push_back(&stream_of(c, r).stream);
    for (const auto* x : s) t.cell_int(static_cast<long long>(x->bytes));
    for (const auto* x : s) t.cell(raw / static_cast<double>(x->bytes), 4);
    for (const auto* x : s) t.cell(x->def);
    for (const auto* x : s) t.cell(x->def_cm, 4);
    std::string source;
    for (const auto& bw : bandwidth_labels()) {
      std::vector<std::optional<double>> e;
      std::optional<double> e_budget;
      bool realtime = true;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const WnicFigure* w = wnic_at(*s[k], bw);
        e.push_back(w ? std::optional<double>(w->energy_mJ) : std::nullopt);
        if (w) {
          realtime = realtime && w->realtime;
          if (source.empty()) source = w->source;
        }
        if (rows[k] == budget) e_budget = e.back();
        t.cell(e.back(), 3);
      }
      if (budget)
        for (std::size_t k = 0; k < rows.size(); ++k)
          if (rows[k] != budget) t.cell(quotient(e[k], e_budget), 6);
      t.cell_bool(realtime);
    }
    t.cell(source);
    for (const auto* x : s) t.cell(x->params);
    t.end_row();
  }
  return t;
}

CsvTable build_table2(const std::vector<ClipStudy>& clips) {
  const auto rows = layout(clips, &StudyStream::table2);
  std::vector<const StudyStream*> references;
  for (const auto* r : rows)
    if (r->budget || r->reference) references.push_back(r);
  const std::vector<std::string> cells2 = shared_names(clips, &ClipStudy::table2_cells);
  std::vector<std::string> h = {"motion", "clip", "frames", "fps", "raw_bytes", "f", "budget_bytes", "budget_row"};
  for (const auto* r : rows) {
    const std::string p = r->prefix();
    if (r->fits_budget) h.push_back(p + "_feasible");
    for (const auto& n : r->settings) h.push_back(p + "_" + n.name);
    if (!r->settings.empty()) h.push_back(p + "_settings");  // the same in one text: compare's QCP check
    for (const char* c : {"bytes", "def_units", "def_cm", "max_error_cm", "params"}) h.push_back(p + "_" + c);
    decode_header(h, p);
    for (const auto* ref : references)
      if (ref != r) h.push_back(fmt::format("{}_over_{}_decode_cost", p, ref->prefix()));
  }
  h.insert(h.end(), cells2.begin(), cells2.end());
  for (const char* c : {"decode_cpu", "decode_pinning", "load_before", "load_after", "online_cpus", "decode_s"})
    h.push_back(c);
  CsvTable t(h);
  for (const auto& c : clips) {
    id_cells(t, c);
    t.cell_int(static_cast<long long>(c.raw_bytes)).cell(c.f, 6);
    t.cell_int(static_cast<long long>(c.budget_bytes)).cell(c.budget() ? c.budget()->label : std::string());
    for (const auto* like : rows) {
      const StudyStream& r = stream_of(c, like);
      if (r.fits_budget) t.cell_bool(r.feasible);
      if (r.settings.size() != like->settings.size())
        throw std::logic_error("clip " + c.clip + ": row " + r.label + " has other settings than the first clip's");
      for (const auto& n : r.settings) put(t, n.cell);
      if (!r.settings.empty()) t.cell(settings_text(r));
      t.cell_int(static_cast<long long>(r.stream.bytes)).cell(r.stream.def).cell(r.stream.def_cm, r.def_cm_precision);
      t.cell(r.stream.max_error_cm).cell(r.stream.params);
      decode_cells(t, r.decode);
      for (const auto* ref : references)
        if (ref != like) t.cell(cost_ratio(r.decode, stream_of(c, ref).decode), 9);
    }
    shared_cells(t, c, &ClipStudy::table2_cells, cells2);
    t.cell_int(c.decode_cpu).cell(c.decode_pinning);
    t.cell(c.load_before >= 0 ? std::optional<double>(c.load_before) : std::nullopt, 2);
    t.cell(c.load_after >= 0 ? std::optional<double>(c.load_after) : std::nullopt, 2);
    t.cell_int(c.online_cpus).cell(c.decode_seconds, 3);
    t.end_row();
  }
  return t;
}

CsvTable build_table3(const std::vector<ClipStudy>& clips) {
  // The searches run on `<name>_threads` OpenMP threads, and again on one (the _1t columns).
  std::vector<const StudyStream*> encodes, searches;
  if (!clips.empty())
    for (const auto& s : clips.front().streams) {
      if (!s.encode_timing.empty()) encodes.push_back(&s);
      if (!s.search_timing.empty()) searches.push_back(&s);
    }
  const std::vector<std::string> cells3 = shared_names(clips, &ClipStudy::table3_cells);
  std::vector<std::string> h = {"motion", "clip", "frames", "fps"};
  for (const auto* r : encodes)
    for (const char* c : {"_encode_ms_median", "_encode_ms_min", "_encode_reps"}) h.push_back(r->encode_timing + c);
  for (const auto* r : searches) {
    for (const char* c : {"_ms_median", "_ms_min", "_reps", "_threads", "_1t_ms_median", "_1t_ms_min", "_1t_reps"})
      h.push_back(r->search_timing + c);
  }
  h.insert(h.end(), cells3.begin(), cells3.end());
  h.push_back("time_source");
  // The spread of every timing: wall (steady_clock) and, for the single-threaded encodes, thread CPU time.
  for (const auto* r : encodes) {
    stat_header(h, r->encode_timing + "_encode_ms", false, true);
    stat_header(h, r->encode_timing + "_encode_cpu_ms", false);
  }
  for (const auto* r : searches) {
    stat_header(h, r->search_timing + "_ms", false, true);
    stat_header(h, r->search_timing + "_1t_ms", false, true);
  }
  CsvTable t(h);
  for (const auto& c : clips) {
    id_cells(t, c);
    auto timing = [&](const Timing& tm) {
      const bool timed = tm.reps > 0;
      t.cell(timed ? std::optional<double>(tm.median_ms) : std::nullopt, 4);
      t.cell(timed ? std::optional<double>(tm.min_ms) : std::nullopt, 4);
      t.cell_int(static_cast<long long>(tm.reps));
    };
    for (const auto* like : encodes) timing(stream_of(c, like).encode);
    for (const auto* like : searches) {
      const StudyStream& r = stream_of(c, like);
      timing(r.search);
      t.cell_int(r.search.threads);
      timing(r.search_single);
    }
    shared_cells(t, c, &ClipStudy::table3_cells, cells3);
    t.cell("measured:steady_clock");
    for (const auto* like : encodes) {
      const StudyStream& r = stream_of(c, like);
      stat_cells(t, &r.encode.wall_ms, false, 4, true);
      stat_cells(t, &r.encode.cpu_ms, false, 4);
    }
    for (const auto* like : searches) {
      const StudyStream& r = stream_of(c, like);
      stat_cells(t, &r.search.wall_ms, false, 4, true);
      stat_cells(t, &r.search_single.wall_ms, false, 4, true);
    }
    t.end_row();
  }
  return t;
}

CsvTable build_samples(const std::vector<ClipStudy>& clips) {
  // Then the machine's state over the interval each sample was timed in (energy/machine_state.h; machine.json
  // "machine_state" names each column's source): empty where it was not read.
  std::vector<std::string> header{"clip", "codec", "measure", "unit", "meter", "rep", "round", "value"};
  for (const auto& sig : machine_state_signals()) header.push_back(sig.column);
  CsvTable t(header);
  auto rows = [&](const std::string& clip, const std::string& codec, const std::string& measure, const std::string& unit,
                  const std::string& meter, const std::vector<double>& v, const std::vector<int>& rounds = {},
                  const std::vector<MachineState>& state = {}) {
    for (std::size_t r = 0; r < v.size(); ++r) {
      t.cell(clip).cell(codec).cell(measure).cell(unit).cell(meter).cell_int(static_cast<long long>(r + 1));
      t.cell_int(r < rounds.size() ? rounds[r] : 1);
      t.cell(v[r], 4);
      for (const auto& sig : machine_state_signals())
        t.cell(r < state.size() && state.size() == v.size() ? state_value(state[r], sig.column) : std::nullopt, 4);
      t.end_row();
    }
  };
  for (const auto& c : clips) {
    for (const DecodeCost* d : c.decode_costs())
      for (const auto& s : d->samples) rows(c.clip, d->codec, s.measure, s.unit, s.meter, s.values, s.rounds, s.state);
    if (c.speed_probe)
      for (const auto& s : c.speed_probe->samples)
        rows(c.clip, c.speed_probe->codec, s.measure, s.unit, s.meter, s.values, s.rounds, s.state);
    auto timing = [&](const std::string& codec, const char* measure, const char* meter, const Timing& tm,
                      const std::vector<double>& v) { rows(c.clip, codec, measure, "ms", meter, v, tm.rounds, tm.state); };
    for (const auto& r : c.streams) {
      if (!r.encode_timing.empty()) {
        timing(r.label, "encode_wall_ms", r.encode.meter.c_str(), r.encode, r.encode.wall_ms);
        timing(r.label, "encode_cpu_ms", "thread-cputime", r.encode, r.encode.cpu_ms);
      }
      if (!r.search_timing.empty()) {
        timing(r.label, (r.search_timing + "_ms").c_str(), r.search.meter.c_str(), r.search, r.search.wall_ms);
        timing(r.label, (r.search_timing + "_1t_ms").c_str(), r.search_single.meter.c_str(), r.search_single,
               r.search_single.wall_ms);
      }
    }
  }
  return t;
}

std::map<std::string, CsvTable> build_figures(const ClipStudy& c) {
  std::vector<const FigureRows*> blocks;
  for (const auto& f : c.figures) blocks.push_back(&f);
  std::stable_sort(blocks.begin(), blocks.end(), [](const FigureRows* a, const FigureRows* b) { return a->order < b->order; });
  std::map<std::string, CsvTable> out;
  for (const FigureRows* f : blocks) {
    std::string name = f->file;
    if (const auto at = name.find("{motion}"); at != std::string::npos) name.replace(at, 8, c.motion);
    auto it = out.find(name);
    if (it == out.end()) it = out.emplace(name, CsvTable(f->header)).first;
    if (it->second.header() != f->header) throw std::logic_error(name + ": blocks with other columns");
    for (const auto& row : f->rows) {
      for (const auto& cell : row) put(it->second, cell);
      it->second.end_row();
    }
  }
  return out;
}

nlohmann::json energy_json(const std::vector<ClipStudy>& clips) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : clips)
    for (const DecodeCost* d : c.decode_costs()) {
      const Measurement& e = d->energy_per_frame_J;
      auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
      nlohmann::json whole = nlohmann::json::object();
      for (auto [name, w] : {std::pair{"hwmon", &d->hwmon_energy}, std::pair{"battery", &d->battery_energy}})
        whole[name] = {{"energy_per_frame_J", opt(w->per_frame_J.value)},
                       {"uncertainty_per_frame_J", w->per_frame_J.value ? opt(w->uncertainty_J) : nlohmann::json(nullptr)},
                       {"source", w->per_frame_J.provenance.label()},
                       {"work_power_W", opt(w->work_power_W)}, {"idle_power_W", opt(w->idle_power_W)},
                       {"spread_per_frame_J", opt(w->spread_per_frame_J)},
                       {"process_cpu_s_per_frame", opt(w->process_cpu_s_per_frame)},
                       {"window_s", w->window_s}, {"pairs", w->pairs}, {"pairs_used", w->pairs_used}};
      cells.push_back({{"clip", c.clip}, {"codec", d->codec},
                       {"energy_per_frame_J", e.value ? nlohmann::json(*e.value) : nlohmann::json(nullptr)},
                       {"source", e.provenance.label()}, {"warnings", d->warnings}, {"domains", d->energy_domains},
                       {"whole_machine", whole}});
    }
  return {{"what", "decode energy per frame and, where RAPL measured it, each package domain's figures"},
          {"cells", cells}};
}

void write_tables(const std::filesystem::path& dir, const std::vector<ClipStudy>& clips) {
  // *_source cells hold short codes; provenance.csv holds their full text.
  ProvenanceLegend legend;
  for (auto [t, name] : {std::pair{build_table1(clips), "table1.csv"}, std::pair{build_table2(clips), "table2.csv"},
                         std::pair{build_table3(clips), "table3.csv"}}) {
    legend.shorten(t);
    t.write(dir / name);
  }
  legend.table().write(dir / "provenance.csv");
  build_samples(clips).write(dir / "samples.csv");
  write_file_atomic(dir / "energy.json", energy_json(clips).dump(2) + "\n");
  for (const auto& c : clips)
    for (const auto& [name, table] : build_figures(c)) table.write(dir / name);
}

}  // namespace bap::report
