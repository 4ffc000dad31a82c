#include "reports/tables.h"

#include <fmt/format.h>

#include "reports/legend.h"

namespace bap::report {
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

void decode_header(std::vector<std::string>& h, const std::string& p) {
  for (const char* c : {"decode_cycles_per_frame", "decode_cycles_source", "decode_instructions_per_frame",
                        "decode_instructions_source", "decode_energy_uJ_per_frame", "decode_energy_source",
                        "decode_ns_per_frame", "decode_ns_source", "decode_ns_per_value", "decode_us_per_call_median",
                        "decode_us_per_call_min", "decode_us_per_call_max", "decode_reps", "bus_mw_energy_mJ",
                        "bus_cm_energy_mJ", "bus_mg_energy_mJ", "bus_energy_mJ", "bus_energy_source"})
    h.push_back(p + "_" + c);
}

void decode_cells(CsvTable& t, const DecodeCost& d) {
  measurement_cells(t, d.cycles_per_frame, 1.0, 1);
  measurement_cells(t, d.instructions_per_frame, 1.0, 1);
  measurement_cells(t, d.energy_per_frame_J, 1e6, 4);
  measurement_cells(t, d.ns_per_frame, 1.0, 1);
  const bool timed = d.reps > 0;
  auto timed_cell = [&](double v, int precision) {
    t.cell(timed ? std::optional<double>(v) : std::nullopt, precision);
  };
  timed_cell(d.values_per_call ? d.ns_per_call_median / static_cast<double>(d.values_per_call) : 0.0, 3);
  timed_cell(d.ns_per_call_median / 1e3, 3);
  timed_cell(d.ns_per_call_min / 1e3, 3);
  timed_cell(d.ns_per_call_max / 1e3, 3);
  t.cell_int(static_cast<long long>(d.reps));
  // bus energies: mw, cm, mg, total (modeled), one source
  for (std::size_t k = 0; k < 4; ++k)
    t.cell(k < d.bus.size() ? d.bus[k].value : std::nullopt, 6);
  t.cell(d.bus.empty() ? std::string("unavailable:not decoded in this run") : d.bus.back().provenance.label());
}

void choice_header(std::vector<std::string>& h, const std::string& p) {
  for (const char* c : {"feasible", "fdf", "nd", "bits", "packed", "bytes", "def", "def_cm", "max_error_cm"})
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
                                "mpeg4_def", "bai_fdf0_def", "bai_fdf6_def",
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
  h.push_back("mpeg4_def");
  h.push_back("mpeg4_def_cm");
  decode_header(h, "mpeg4");
  decode_header(h, "bai8");
  decode_header(h, "bai_packed");
  h.push_back("bai8_over_mpeg4_decode_cycles");
  h.push_back("bai_packed_over_mpeg4_decode_cycles");
  choice_header(h, "bai_closed");
  decode_header(h, "bai_closed");
  h.push_back("bai_closed_over_mpeg4_decode_cycles");
  h.push_back("grid_points");
  h.push_back("nd_step");
  CsvTable t(h);
  for (const auto& c : clips) {
    id_cells(t, c);
    t.cell_int(static_cast<long long>(c.raw_bytes)).cell_int(static_cast<long long>(c.mpeg4.bytes)).cell(c.f, 6);
    t.cell_int(static_cast<long long>(c.budget_bytes));
    choice_cells(t, c.bai8);
    choice_cells(t, c.bai_packed);
    t.cell(c.mpeg4.def).cell(c.mpeg4.def_cm, 4);
    decode_cells(t, c.mpeg4_decode);
    decode_cells(t, c.bai8_decode);
    decode_cells(t, c.bai_packed_decode);
    auto ratio = [&](const DecodeCost& d) {
      // only between figures of the same kind from the same meter
      if (d.cycles_per_frame.provenance.detail != c.mpeg4_decode.cycles_per_frame.provenance.detail)
        return std::optional<double>();
      return quotient(d.cycles_per_frame.value, c.mpeg4_decode.cycles_per_frame.value);
    };
    t.cell(ratio(c.bai8_decode), 6).cell(ratio(c.bai_packed_decode), 6);
    choice_cells(t, c.bai_closed);
    decode_cells(t, c.bai_closed_decode);
    t.cell(ratio(c.bai_closed_decode), 6);
    t.cell_int(static_cast<long long>(c.bai8.grid_points)).cell_int(c.nd_step);
    t.end_row();
  }
  return t;
}

CsvTable build_table3(const std::vector<ClipStudy>& clips) {
  CsvTable t({"motion", "clip", "frames", "fps", "bai_encode_ms_median", "bai_encode_ms_min", "bai_encode_reps",
              "qcp_search_ms_median", "qcp_search_ms_min", "qcp_search_reps", "qcp_search_grid_points",
              "mpeg4_encode_ms_median", "mpeg4_encode_ms_min", "mpeg4_encode_reps", "time_source"});
  for (const auto& c : clips) {
    id_cells(t, c);
    for (const Timing* tm : {&c.bai_encode, &c.qcp_search}) {
      t.cell(tm->median_ms, 4).cell(tm->min_ms, 4).cell_int(static_cast<long long>(tm->reps));
      if (tm == &c.qcp_search) t.cell_int(static_cast<long long>(c.grid8.size()));
    }
    t.cell(c.mpeg4_encode.median_ms, 4).cell(c.mpeg4_encode.min_ms, 4).cell_int(static_cast<long long>(c.mpeg4_encode.reps));
    t.cell("measured:" + c.mpeg4_encode.meter);
    t.end_row();
  }
  return t;
}

CsvTable build_fig4(const ClipStudy& c) {
  CsvTable t({"fdf", "nd", "bits", "def", "def_cm", "max_error_cm"});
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
  // series: bai-open (the paper's curve), bai-closed (closed-loop indexing), mpeg4 (the reference point)
  CsvTable t({"series", "f", "budget_bytes", "feasible", "fdf", "nd", "file_bytes", "def", "def_cm"});
  auto curve = [&](const char* series, const std::vector<CurveCell>& cells) {
    for (const auto& p : cells) {
      t.cell(std::string(series)).cell(p.f, 4).cell_int(static_cast<long long>(p.f * static_cast<double>(c.raw_bytes)));
      t.cell_bool(p.feasible);
      if (p.feasible) {
        t.cell_int(p.fdf).cell_int(p.nd).cell_int(static_cast<long long>(p.file_bytes)).cell(p.def);
        t.cell(p.def * c.metres_per_unit * 100, 4);
      } else {
        t.cell("").cell("").cell("").cell("").cell("");
      }
      t.end_row();
    }
  };
  curve("bai-open", c.curve);
  curve("bai-closed", c.curve_closed);
  t.cell(std::string("mpeg4")).cell(c.f, 4).cell_int(static_cast<long long>(c.mpeg4.bytes)).cell_bool(true);
  t.cell("").cell("").cell_int(static_cast<long long>(c.mpeg4.bytes)).cell(c.mpeg4.def).cell(c.mpeg4.def_cm, 4);
  t.end_row();
  return t;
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
  for (const auto& c : clips) {
    build_fig4(c).write(dir / ("fig4_" + c.motion + ".csv"));
    build_fig5(c).write(dir / ("fig5_" + c.motion + ".csv"));
    build_fig6(c).write(dir / ("fig6_" + c.motion + ".csv"));
  }
}

}  // namespace bap::report
