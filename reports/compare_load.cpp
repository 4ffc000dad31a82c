#include "reports/compare_load.h"

#include <algorithm>
#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "base/atomic_file.h"
#include "base/error.h"
#include "energy/machine_state.h"
#include "reports/compare_stats.h"
#include "reports/csv.h"
#include "reports/run_manifest.h"

namespace bap::report::compare_load {
namespace fs = std::filesystem;

namespace {

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool has_column(const CsvTable& t, const std::string& c) {
  for (const auto& h : t.header())
    if (h == c) return true;
  return false;
}

// "measured:perf:cycles" -> "perf:cycles"; "measured:tsc reference cycles at ..." -> "tsc".
std::string meter_of_source(const std::string& source) {
  std::string s = source.rfind("measured:", 0) == 0 ? source.substr(9) : source;
  if (s.rfind("tsc", 0) == 0 || s.rfind("arm generic timer", 0) == 0) return "tsc";  // aarch64: the generic timer
  return s.substr(0, s.find(' '));
}

void add_cell(Folder& f, CellKey key, CellData d) {
  if (!f.cells.count(key)) f.order.push_back(key);
  f.cells[key] = std::move(d);
}

void read_samples(const fs::path& file, Folder& f) {
  const CsvTable t = read_csv(file);
  for (const char* c : {"clip", "codec", "measure", "unit", "meter", "rep", "value"})
    if (!has_column(t, c)) throw InputError::at_line(file.string(), 1, std::string("no column ") + c);
  const bool with_rounds = has_column(t, "round");  // runs made before decode rounds have none
  std::vector<std::string> state_columns;  // runs made before the machine's state was recorded have none
  for (const auto& sig : machine_state_signals())
    if (has_column(t, sig.column)) state_columns.push_back(sig.column);
  f.has_state = !state_columns.empty();
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    const auto line = static_cast<std::uint64_t>(r + 2);
    CellKey key{t.at(r, "clip"), t.at(r, "codec"), t.at(r, "measure")};
    if (key.clip.empty() || key.codec.empty() || key.measure.empty())
      throw InputError::at_line(file.string(), line, "empty clip, codec or measure");
    auto v = number(t.at(r, "value"));
    if (!v) throw InputError::at_line(file.string(), line, "value '" + t.at(r, "value") + "' is not a finite number");
    if (!f.cells.count(key)) {
      f.order.push_back(key);
      f.cells[key] = {t.at(r, "unit"), t.at(r, "meter"), {}, std::nullopt, {}, {}};
    }
    CellData& d = f.cells[key];
    if (d.unit != t.at(r, "unit"))
      throw InputError::at_line(file.string(), line,
                                fmt::format("unit '{}' differs from the cell's earlier '{}'", t.at(r, "unit"), d.unit));
    d.samples.push_back(*v);
    if (with_rounds) {
      const std::string& cell = t.at(r, "round");
      int round = 0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), round);
      if (ec != std::errc() || end != cell.data() + cell.size() || round < 1)
        throw InputError::at_line(file.string(), line, "round '" + cell + "' is not a positive integer");
      d.rounds.push_back(round);
    }
    for (const std::string& col : state_columns) {
      const std::string& cell = t.at(r, col);
      if (cell.empty()) continue;  // not read over this interval (why: machine.json "machine_state")
      auto v = number(cell);
      if (!v || *v < 0)
        throw InputError::at_line(file.string(), line, col + " '" + cell + "' is not a non-negative number");
      d.state[col].push_back(*v);
    }
  }
  for (auto& [key, d] : f.cells) d.median = median_of(d.samples);
}

// table2.csv of a run made before samples.csv existed: one median per codec and figure.
void read_old_table2(const CsvTable& t, Folder& f) {
  std::vector<std::string> codecs;  // the prefixes of its decode columns (those runs' labels had no '-')
  for (const auto& h : t.header())
    for (const std::string tail : {"_decode_cycles_per_frame", "_decode_ns_per_frame", "_decode_energy_uJ_per_frame"})
      if (h.ends_with(tail) && h.size() > tail.size()) {
        const std::string p = h.substr(0, h.size() - tail.size());
        if (std::find(codecs.begin(), codecs.end(), p) == codecs.end()) codecs.push_back(p);
      }
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    const std::string clip = t.at(r, "clip");
    for (const std::string& codec : codecs) {
      const std::string p = std::string(codec) + "_decode_";
      if (has_column(t, p + "cycles_per_frame") && has_column(t, p + "cycles_source")) {
        const std::string src = t.at(r, p + "cycles_source");
        const std::string meter = meter_of_source(src);
        if (auto v = number(t.at(r, p + "cycles_per_frame")); v && src.rfind("measured:", 0) == 0) {
          if (meter == "tsc") add_cell(f, {clip, codec, kTscMeasure}, {"ticks", meter, {}, v, {}, {}});
          else add_cell(f, {clip, codec, "decode_cycles_per_frame"}, {"cycles", meter, {}, v, {}, {}});
        }
      }
      if (has_column(t, p + "ns_per_frame"))
        if (auto v = number(t.at(r, p + "ns_per_frame")))
          add_cell(f, {clip, codec, "decode_wall_ns_per_frame"}, {"ns", "steady_clock", {}, v, {}, {}});
      if (has_column(t, p + "energy_uJ_per_frame") && has_column(t, p + "energy_source"))
        if (auto v = number(t.at(r, p + "energy_uJ_per_frame")))
          add_cell(f, {clip, codec, "decode_energy_uJ_per_frame"},
                   {"uJ", meter_of_source(t.at(r, p + "energy_source")), {}, v, {}, {}});
    }
  }
}

}  // namespace

Run load_run(const fs::path& dir) {
  Run r;
  r.dir = dir;
  const RunManifest m = read_manifest(dir);
  const std::string mj = (dir / "machine.json").string();
  auto bad_shape = [&](const std::string& what) { throw InputError::whole_file(mj, what); };
  if (!m.machine.is_object() || !m.machine.contains("cpu")) bad_shape("has no machine.cpu object");
  r.machine_state = m.machine_state;
  r.cpu = m.cpu_label();
  r.commit = m.git_commit;
  r.tsc_hz = m.tsc_hz;
  for (const auto& d : m.data) r.data[d.clip] = d.record;
  for (const auto& name : m.folders) {
    r.folders.push_back(name);
    Folder& f = r.folder[name];
    const fs::path t2 = dir / name / "table2.csv";
    const fs::path samples = dir / name / "samples.csv";
    std::optional<CsvTable> table2;
    if (fs::exists(t2)) table2 = read_csv(t2);
    if (table2 && has_column(*table2, "clip") && has_column(*table2, "motion"))
      for (std::size_t row = 0; row < table2->rows().size(); ++row) {
        const std::string clip = table2->at(row, "clip");
        f.motion_of[clip] = table2->at(row, "motion");
        for (const auto& col : table2->header())
          if (col.ends_with(kSettingsSuffix)) f.qcp[clip][col] = table2->at(row, col);
      }
    if (fs::exists(samples)) {
      f.has_samples = true;
      read_samples(samples, f);
    } else if (table2) {
      if (!has_column(*table2, "clip")) throw InputError::at_line(t2.string(), 1, "no column clip");
      read_old_table2(*table2, f);
    } else {
      throw UsageError(fmt::format("{}: neither samples.csv nor table2.csv", (dir / name).string()));
    }
  }
  if (r.folders.empty()) throw InputError::whole_file(mj, "lists no result folders");
  return r;
}

}  // namespace bap::report::compare_load
