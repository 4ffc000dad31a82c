#include "reports/distribution.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "base/error.h"

namespace bap::report {

double percentile_sorted(const std::vector<double>& v, double p) {
  if (v.empty()) throw std::logic_error("percentile of no values");
  const double h = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Spread spread_of(std::vector<double> values) {
  Spread s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.p10 = percentile_sorted(values, 0.10);
  s.median = percentile_sorted(values, 0.50);
  s.p90 = percentile_sorted(values, 0.90);
  s.min = values.front();
  s.max = values.back();
  return s;
}

namespace {

bool has(const CsvTable& t, const std::string& col) {
  const auto& h = t.header();
  return std::find(h.begin(), h.end(), col) != h.end();
}

// Codecs of a table: every prefix P with a P_bytes column and a DEF or decode-cost column.
std::vector<std::string> codecs_of(const CsvTable& t) {
  std::vector<std::string> out;
  for (const auto& c : t.header()) {
    const std::string suffix = "_bytes";
    if (c.size() <= suffix.size() || c.compare(c.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string p = c.substr(0, c.size() - suffix.size());
    if (p != "raw" && p != "budget" && (has(t, p + "_def_cm") || has(t, p + "_decode_cost_per_frame"))) out.push_back(p);
  }
  return out;
}

// "modeled:cpu:...", "measured:rapl:..." -> "modeled:cpu", "measured:rapl": ratios only within one kind.
std::string kind_of(const std::string& source) {
  const auto a = source.find(':');
  if (a == std::string::npos) return source;
  const auto b = source.find_first_of(": ", a + 1);
  return source.substr(0, b);
}

class Reader {
 public:
  Reader(const std::string& folder, const std::string& file, const CsvTable& t, FolderFigures& out)
      : folder_(folder), file_(folder + "/" + file), t_(t), out_(out) {}

  std::optional<double> number(std::size_t row, const std::string& col) const {
    const std::string& s = t_.at(row, col);
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v))
      throw InputError::at_line(file_, row + 2, fmt::format("{} is '{}', not a number", col, s));
    return v;
  }

  // Adds one value per row (or counts it missing) for codec/metric.
  template <class F>
  void metric(const std::string& codec, const std::string& metric, const std::string& unit, F&& value_and_source) {
    std::size_t missing = 0;
    for (std::size_t r = 0; r < t_.rows().size(); ++r) {
      auto [v, source] = value_and_source(r);
      if (!v) {
        ++missing;
        continue;
      }
      out_.values.push_back({folder_, codec, metric, unit, t_.at(r, "clip"), t_.at(r, "motion"), *v, source});
    }
    out_.missing.emplace_back(codec, metric, missing);
  }

  const CsvTable& table() const { return t_; }

 private:
  std::string folder_, file_;
  const CsvTable& t_;
  FolderFigures& out_;
};

using Value = std::pair<std::optional<double>, std::string>;

void stream_metrics(Reader& rd, const std::string& p, const std::string& table) {
  const CsvTable& t = rd.table();
  rd.metric(p, "size_ratio", "bytes/raw bytes", [&](std::size_t r) -> Value {
    auto b = rd.number(r, p + "_bytes"), raw = rd.number(r, "raw_bytes");
    if (!b || !raw || *raw <= 0) return {std::nullopt, ""};
    return {*b / *raw, "deterministic: " + table};
  });
  if (has(t, p + "_def_cm"))
    rd.metric(p, "def_cm", "cm",
              [&](std::size_t r) -> Value { return {rd.number(r, p + "_def_cm"), "deterministic: " + table}; });
  if (has(t, p + "_max_error_cm"))
    rd.metric(p, "max_error_cm", "cm",
              [&](std::size_t r) -> Value { return {rd.number(r, p + "_max_error_cm"), "deterministic: " + table}; });
}

}  // namespace

// The budget row's column prefix (table2.csv's budget_row, '-' as '_'), or empty for a run made before it.
std::string budget_prefix(const CsvTable& table2) {
  if (!has(table2, "budget_row") || table2.rows().empty()) return "";
  std::string p = table2.at(0, "budget_row");
  std::replace(p.begin(), p.end(), '-', '_');
  return p;
}

FolderFigures folder_figures(const std::string& folder, const CsvTable& table1, const CsvTable& table2) {
  FolderFigures out;
  Reader t2(folder, "table2.csv", table2, out);
  const std::vector<std::string> codecs2 = codecs_of(table2);
  const std::string b = budget_prefix(table2);
  for (const auto& p : codecs2) {
    stream_metrics(t2, p, "table2.csv");
    if (p == b || b.empty()) continue;
    // Table 2's own ratio: it is only there between figures of one meter and unit.
    if (has(table2, p + "_over_" + b + "_decode_cost"))
      t2.metric(p, "decode_cost_over_" + b, "ratio", [&, p](std::size_t r) -> Value {
        std::string meter = has(table2, p + "_decode_cost_meter") ? table2.at(r, p + "_decode_cost_meter") : "";
        if (has(table2, p + "_decode_cost_unit")) meter += " " + table2.at(r, p + "_decode_cost_unit");
        return {t2.number(r, p + "_over_" + b + "_decode_cost"), "measured:" + meter};
      });
    if (has(table2, p + "_decode_energy_uJ_per_frame") && has(table2, b + "_decode_energy_uJ_per_frame"))
      t2.metric(p, "decode_energy_over_" + b, "ratio", [&, p](std::size_t r) -> Value {
        const std::string ka = kind_of(table2.at(r, p + "_decode_energy_source"));
        const std::string kb = kind_of(table2.at(r, b + "_decode_energy_source"));
        auto x = t2.number(r, p + "_decode_energy_uJ_per_frame"), y = t2.number(r, b + "_decode_energy_uJ_per_frame");
        if (!x || !y || *y == 0 || ka != kb) return {std::nullopt, ""};
        return {*x / *y, ka};
      });
  }
  Reader t1(folder, "table1.csv", table1, out);
  for (const auto& p : codecs_of(table1)) {
    if (std::find(codecs2.begin(), codecs2.end(), p) == codecs2.end()) stream_metrics(t1, p, "table1.csv");
    if (b.empty()) continue;
    for (const auto& col : table1.header()) {
      const std::string mid = p + "_over_" + b + "_energy_";
      if (col.rfind(mid, 0) != 0) continue;
      const std::string link = col.substr(mid.size());
      t1.metric(p, "wnic_energy_over_" + b + "_" + link, "ratio", [&, col](std::size_t r) -> Value {
        return {t1.number(r, col), has(table1, "energy_source") ? kind_of(table1.at(r, "energy_source")) : ""};
      });
    }
  }
  return out;
}

CsvTable distribution_table(const std::vector<FolderFigures>& folders) {
  CsvTable t({"folder", "codec", "metric", "unit", "clips", "missing", "p10", "median", "p90", "min", "max", "source"});
  for (const auto& f : folders)
    for (const auto& [codec, metric, missing] : f.missing) {
      std::vector<double> v;
      std::set<std::string> sources;
      std::string folder, unit;
      for (const auto& x : f.values)
        if (x.codec == codec && x.metric == metric) {
          v.push_back(x.value);
          sources.insert(x.source);
          folder = x.folder;
          unit = x.unit;
        }
      if (v.empty()) continue;  // unavailable on every clip: no row rather than a made-up number
      const Spread s = spread_of(v);
      std::string src;
      for (const auto& x : sources) src += (src.empty() ? "" : "; ") + x;
      t.cell(folder).cell(codec).cell(metric).cell(unit).cell_int(static_cast<long long>(s.n));
      t.cell_int(static_cast<long long>(missing));
      t.cell(s.p10, 9).cell(s.median, 9).cell(s.p90, 9).cell(s.min, 9).cell(s.max, 9).cell(src);
      t.end_row();
    }
  return t;
}

CsvTable distribution_values_table(const std::vector<FolderFigures>& folders) {
  CsvTable t({"folder", "codec", "metric", "unit", "clip", "motion", "value", "source"});
  for (const auto& f : folders)
    for (const auto& x : f.values) {
      t.cell(x.folder).cell(x.codec).cell(x.metric).cell(x.unit).cell(x.clip).cell(x.motion).cell(x.value, 9).cell(x.source);
      t.end_row();
    }
  return t;
}

}  // namespace bap::report
