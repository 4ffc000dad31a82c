#include "reports/tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>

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

void choice_header(std::vector<std::string>& h, const std::string& p) {
  for (const char* c : {"feasible", "fdf", "nd", "bits", "packed", "bytes", "def_units", "def_cm", "max_error_cm"})
    h.push_back(p + "_" + c);
}

void choice_cells(CsvTable& t, const QcpChoice& q) {
  t.cell_bool(q.feasible).cell_int(q.fdf).cell_int(q.nd).cell_int(q.bits).cell_bool(q.packed);
  t.cell_int(static_cast<long long>(q.bytes)).cell(q.def).cell(q.def_cm).cell(q.max_error_cm);
}

void id_cells(CsvTable& t, const ClipStudy& c) {
  t.cell(c.motion).cell(c.clip).cell_int(static_cast<long long>(c.frames)).cell(c.fps, 3);
}

}  // namespace

CsvTable build_table1(const std::vector<ClipStudy>& clips) {
  std::vector<std::string> h = {"motion", "clip", "frames", "fps", "duration_s", "raw_bytes",
                                "mpeg4_bytes", "bai_fdf0_bytes", "bai_fdf6_bytes",
                                "mpeg4_compression_ratio", "bai_fdf0_compression_ratio", "bai_fdf6_compression_ratio",
                                "mpeg4_def_units", "bai_fdf0_def_units", "bai_fdf6_def_units",
                                "mpeg4_def_cm", "bai_fdf0_def_cm", "bai_fdf6_def_cm"};
  for (const auto& bw : bandwidth_labels()) {
    for (const char* c : {"mpeg4", "bai_fdf0", "bai_fdf6"}) h.push_back(fmt::format("{}_energy_mJ_{}", c, bw));
    h.push_back("bai_fdf0_over_mpeg4_energy_" + bw);
    h.push_back("bai_fdf6_over_mpeg4_energy_" + bw);
    h.push_back("realtime_" + bw);
  }
  h.push_back("energy_source");
  h.push_back("bai_params");
  h.push_back("mpeg4_params");
  CsvTable t(h);
  for (const auto& c : clips) {
    const double raw = static_cast<double>(c.raw_bytes);
    t.cell(c.motion).cell(c.clip).cell_int(static_cast<long long>(c.frames)).cell(c.fps, 3).cell(c.duration_s, 4);
    t.cell_int(static_cast<long long>(c.raw_bytes));
    for (const auto* s : {&c.mpeg4, &c.bai_fdf0, &c.bai_fdf6}) t.cell_int(static_cast<long long>(s->bytes));
    for (const auto* s : {&c.mpeg4, &c.bai_fdf0, &c.bai_fdf6}) t.cell(raw / static_cast<double>(s->bytes), 4);
    for (const auto* s : {&c.mpeg4, &c.bai_fdf0, &c.bai_fdf6}) t.cell(s->def);
    for (const auto* s : {&c.mpeg4, &c.bai_fdf0, &c.bai_fdf6}) t.cell(s->def_cm, 4);
    std::string source;
    for (const auto& bw : bandwidth_labels()) {
      std::optional<double> e[3];
      bool realtime = true;
      int k = 0;
      for (const auto* s : {&c.mpeg4, &c.bai_fdf0, &c.bai_fdf6}) {
        const WnicFigure* w = wnic_at(*s, bw);
        if (w) {
          e[k] = w->energy_mJ;
          realtime = realtime && w->realtime;
          if (source.empty()) source = w->source;
        }
        t.cell(e[k], 3);
        ++k;
      }
      t.cell(quotient(e[1], e[0]), 6).cell(quotient(e[2], e[0]), 6).cell_bool(realtime);
    }
    t.cell(source).cell(c.bai_fdf0.params).cell(c.mpeg4.params);
    t.end_row();
  }
  return t;
}

CsvTable build_table2(const std::vector<ClipStudy>& clips) {
  std::vector<std::string> h = {"motion", "clip", "frames", "fps", "raw_bytes", "mpeg4_bytes", "f", "budget_bytes"};
  choice_header(h, "bai8");
  choice_header(h, "bai_packed");
  h.push_back("mpeg4_def_units");
  h.push_back("mpeg4_def_cm");
  h.push_back("mpeg4_max_error_cm");
  h.push_back("mpeg4_fast_bytes");
  decode_header(h, "mpeg4");
  decode_header(h, "mpeg4_fast");
  decode_header(h, "bai8");
  decode_header(h, "bai_packed");
  h.push_back("mpeg4_fast_over_mpeg4_decode_cost");
  h.push_back("bai8_over_mpeg4_decode_cost");
  h.push_back("bai_packed_over_mpeg4_decode_cost");
  h.push_back("bai8_over_mpeg4_fast_decode_cost");
  choice_header(h, "bai_closed");
  decode_header(h, "bai_closed");
  h.push_back("bai_closed_over_mpeg4_decode_cost");
  // bounded-rans and bounded-pack at the equal-size budget: each --max-error bisected to the largest file
  // ≤ MPEG-4's bytes
  for (const char* p : {"bounded_rans", "bounded_pack"}) {
    for (const char* c : {"feasible", "max_error_bound_cm", "tighter_bound_cm", "tighter_bound_bytes",
                          "bisection_encode_calls", "bytes", "def_units", "def_cm", "max_error_cm", "params"})
      h.push_back(fmt::format("{}_{}", p, c));
    decode_header(h, p);
    for (const char* over : {"mpeg4", "mpeg4_fast", "bai8"}) h.push_back(fmt::format("{}_over_{}_decode_cost", p, over));
  }
  h.push_back("grid_points");
  h.push_back("nd_step");
  for (const char* c : {"decode_cpu", "decode_pinning", "load_before", "load_after", "online_cpus", "decode_s"})
    h.push_back(c);
  CsvTable t(h);
  for (const auto& c : clips) {
    id_cells(t, c);
    t.cell_int(static_cast<long long>(c.raw_bytes)).cell_int(static_cast<long long>(c.mpeg4.bytes)).cell(c.f, 6);
    t.cell_int(static_cast<long long>(c.budget_bytes));
    choice_cells(t, c.bai8);
    choice_cells(t, c.bai_packed);
    t.cell(c.mpeg4.def).cell(c.mpeg4.def_cm, 4).cell(c.mpeg4.max_error_cm);
    t.cell_int(static_cast<long long>(c.mpeg4_fast.bytes));
    decode_cells(t, c.mpeg4_decode);
    decode_cells(t, c.mpeg4_fast_decode);
    decode_cells(t, c.bai8_decode);
    decode_cells(t, c.bai_packed_decode);
    auto ratio = [](const DecodeCost& a, const DecodeCost& b) {
      // only between figures of one meter and unit
      if (a.cost_meter != b.cost_meter || a.cost_unit != b.cost_unit) return std::optional<double>();
      return quotient(a.cost_per_frame.value, b.cost_per_frame.value);
    };
    t.cell(ratio(c.mpeg4_fast_decode, c.mpeg4_decode), 9).cell(ratio(c.bai8_decode, c.mpeg4_decode), 9);
    t.cell(ratio(c.bai_packed_decode, c.mpeg4_decode), 9).cell(ratio(c.bai8_decode, c.mpeg4_fast_decode), 9);
    choice_cells(t, c.bai_closed);
    decode_cells(t, c.bai_closed_decode);
    t.cell(ratio(c.bai_closed_decode, c.mpeg4_decode), 9);
    for (const auto& [b, d] :
         {std::pair{&c.bounded, &c.bounded_decode}, std::pair{&c.bounded_pack, &c.bounded_pack_decode}}) {
      t.cell_bool(b->feasible).cell(b->bound_cm, 9);
      if (b->tighter_cm > 0) t.cell(b->tighter_cm, 9).cell_int(static_cast<long long>(b->tighter_bytes));
      else t.cell("").cell("");  // the smallest bound fits: no tighter end
      t.cell_int(b->encodes).cell_int(static_cast<long long>(b->stream.bytes));
      t.cell(b->stream.def).cell(b->stream.def_cm, 4).cell(b->stream.max_error_cm).cell(b->stream.params);
      decode_cells(t, *d);
      t.cell(ratio(*d, c.mpeg4_decode), 9).cell(ratio(*d, c.mpeg4_fast_decode), 9).cell(ratio(*d, c.bai8_decode), 9);
    }
    t.cell_int(static_cast<long long>(c.bai8.grid_points)).cell_int(c.nd_step);
    t.cell_int(c.decode_cpu).cell(c.decode_pinning);
    t.cell(c.load_before >= 0 ? std::optional<double>(c.load_before) : std::nullopt, 2);
    t.cell(c.load_after >= 0 ? std::optional<double>(c.load_after) : std::nullopt, 2);
    t.cell_int(c.online_cpus).cell(c.decode_seconds, 3);
    t.end_row();
  }
  return t;
}

CsvTable build_table3(const std::vector<ClipStudy>& clips) {
  // The QCP search runs on `qcp_search_threads` OpenMP threads, and again on one (the _1t columns).
  std::vector<std::string> h = {"motion", "clip", "frames", "fps", "bai_encode_ms_median", "bai_encode_ms_min",
                                "bai_encode_reps", "qcp_search_ms_median", "qcp_search_ms_min", "qcp_search_reps",
                                "qcp_search_grid_points", "qcp_search_threads", "qcp_search_1t_ms_median",
                                "qcp_search_1t_ms_min", "qcp_search_1t_reps", "mpeg4_encode_ms_median",
                                "mpeg4_encode_ms_min", "mpeg4_encode_reps", "time_source"};
  // The spread of every timing: wall (steady_clock) and, for the single-threaded encodes, thread CPU time.
  for (const char* m : {"bai_encode_ms", "bai_encode_cpu_ms", "qcp_search_ms", "qcp_search_1t_ms", "mpeg4_encode_ms",
                        "mpeg4_encode_cpu_ms"})
    stat_header(h, m, false, std::string(m).find("cpu") == std::string::npos);
  CsvTable t(h);
  for (const auto& c : clips) {
    id_cells(t, c);
    t.cell(c.bai_encode.median_ms, 4).cell(c.bai_encode.min_ms, 4).cell_int(static_cast<long long>(c.bai_encode.reps));
    t.cell(c.qcp_search.median_ms, 4).cell(c.qcp_search.min_ms, 4).cell_int(static_cast<long long>(c.qcp_search.reps));
    t.cell_int(static_cast<long long>(c.grid8.size())).cell_int(c.qcp_search.threads);
    const bool single = c.qcp_search_single.reps > 0;
    t.cell(single ? std::optional<double>(c.qcp_search_single.median_ms) : std::nullopt, 4);
    t.cell(single ? std::optional<double>(c.qcp_search_single.min_ms) : std::nullopt, 4);
    t.cell_int(static_cast<long long>(c.qcp_search_single.reps));
    t.cell(c.mpeg4_encode.median_ms, 4).cell(c.mpeg4_encode.min_ms, 4).cell_int(static_cast<long long>(c.mpeg4_encode.reps));
    t.cell("measured:" + c.mpeg4_encode.meter);
    stat_cells(t, &c.bai_encode.wall_ms, false, 4, true);
    stat_cells(t, &c.bai_encode.cpu_ms, false, 4);
    stat_cells(t, &c.qcp_search.wall_ms, false, 4, true);
    stat_cells(t, &c.qcp_search_single.wall_ms, false, 4, true);
    stat_cells(t, &c.mpeg4_encode.wall_ms, false, 4, true);
    stat_cells(t, &c.mpeg4_encode.cpu_ms, false, 4);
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
    auto timing = [&](const char* codec, const char* measure, const char* meter, const Timing& tm,
                      const std::vector<double>& v) { rows(c.clip, codec, measure, "ms", meter, v, tm.rounds, tm.state); };
    timing("mpeg4", "encode_wall_ms", c.mpeg4_encode.meter.c_str(), c.mpeg4_encode, c.mpeg4_encode.wall_ms);
    timing("mpeg4", "encode_cpu_ms", "thread-cputime", c.mpeg4_encode, c.mpeg4_encode.cpu_ms);
    timing("bai8", "encode_wall_ms", c.bai_encode.meter.c_str(), c.bai_encode, c.bai_encode.wall_ms);
    timing("bai8", "encode_cpu_ms", "thread-cputime", c.bai_encode, c.bai_encode.cpu_ms);
    timing("bai8", "qcp_search_ms", c.qcp_search.meter.c_str(), c.qcp_search, c.qcp_search.wall_ms);
    timing("bai8", "qcp_search_1t_ms", c.qcp_search_single.meter.c_str(), c.qcp_search_single, c.qcp_search_single.wall_ms);
  }
  return t;
}

CsvTable build_fig4(const ClipStudy& c) {
  CsvTable t({"fdf", "nd", "bits", "def_units", "def_cm", "max_error_cm"});
  for (const auto& g : c.grid8) {
    t.cell_int(g.fdf).cell_int(g.nd).cell_int(g.bits).cell(g.def).cell(g.def * c.metres_per_unit * 100, 4);
    t.cell(g.max_error * c.metres_per_unit * 100, 4);
    t.end_row();
  }
  return t;
}

CsvTable build_fig6(const ClipStudy& c) {
  CsvTable t({"fdf", "nd", "bits", "size_bytes", "file_bytes", "size_over_raw"});
  for (const auto& g : c.grid8) {
    t.cell_int(g.fdf).cell_int(g.nd).cell_int(g.bits).cell_int(static_cast<long long>(g.size_bytes));
    t.cell_int(static_cast<long long>(g.file_bytes)).cell(static_cast<double>(g.file_bytes) / static_cast<double>(c.raw_bytes));
    t.end_row();
  }
  return t;
}

CsvTable build_fig5(const ClipStudy& c) {
  // series: bai-open (the paper's curve), bai-closed (closed-loop indexing), mpeg4 (MPEG-4's own file).
  // budget_bytes is what a whole BAP-Indexing file may take; the mpeg4_point rows are at MPEG-4's exact size.
  CsvTable t({"series", "f", "budget_bytes", "feasible", "fdf", "nd", "file_bytes", "def_units", "def_cm", "mpeg4_point"});
  auto curve = [&](const char* series, std::vector<CurveCell> cells) {
    // In the order of f, the swept variable: the point at MPEG-4's size is searched last but belongs
    // among the others (a curve plotted in file order doubles back to it).
    std::stable_sort(cells.begin(), cells.end(), [](const CurveCell& a, const CurveCell& b) { return a.f < b.f; });
    for (const auto& p : cells) {
      t.cell(std::string(series)).cell(p.f, 6).cell_int(static_cast<long long>(p.budget_bytes)).cell_bool(p.feasible);
      if (p.feasible) {
        t.cell_int(p.fdf).cell_int(p.nd).cell_int(static_cast<long long>(p.file_bytes)).cell(p.def);
        t.cell(p.def * c.metres_per_unit * 100, 4);
      } else {
        t.cell("").cell("").cell("").cell("").cell("");
      }
      t.cell_bool(p.mpeg4_point);
      t.end_row();
    }
  };
  curve("bai-open", c.curve);
  curve("bai-closed", c.curve_closed);
  t.cell(std::string("mpeg4")).cell(c.f, 6).cell_int(static_cast<long long>(c.mpeg4.bytes)).cell_bool(true);
  t.cell("").cell("").cell_int(static_cast<long long>(c.mpeg4.bytes)).cell(c.mpeg4.def).cell(c.mpeg4.def_cm, 4);
  t.cell_bool(true);
  t.end_row();
  return t;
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
  for (const auto& c : clips) {
    build_fig4(c).write(dir / ("fig4_" + c.motion + ".csv"));
    if (!c.grid8_level.empty()) {  // Fig. 4 again with fdf-order=level
      ClipStudy level = c;
      level.grid8 = c.grid8_level;
      build_fig4(level).write(dir / ("fig4_" + c.motion + "_level.csv"));
    }
    build_fig5(c).write(dir / ("fig5_" + c.motion + ".csv"));
    build_fig6(c).write(dir / ("fig6_" + c.motion + ".csv"));
  }
}

}  // namespace bap::report
