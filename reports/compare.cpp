#include "reports/compare.h"

#include <fmt/format.h>

#include <cmath>
#include <algorithm>
#include <charconv>
#include <map>
#include <set>

#include "codecs/common/atomic_file.h"
#include "codecs/common/error.h"
#include "reports/study.h"

namespace bap::report {
namespace fs = std::filesystem;

namespace {

constexpr const char* kTscMeasure = "decode_tsc_ticks_per_frame";

// How far a decoder's log shift may exceed the speed probe's when the machine changes state (measured
// up to 3x on this project's VM; see the verdict rule in compare_pair).
constexpr double kProbeSensitivity = 3.0;

// A noise run whose speed probe lies this far from the other noise runs' ran in another machine state,
// not in the spread between runs: here the probe moved up to 4.5 % between runs in one state, and
// 1.17–1.26× into the VM's slow one.
constexpr double kOtherStateProbe = 0.10;

bool is_tsc_measure(const std::string& m) { return m == kTscMeasure || m == "probe_tsc_ticks_per_pass"; }
// Instruction counts do not move with the machine's speed: the probe adjusts time and cycles only.
bool adjustable(const std::string& m) { return m.rfind("decode_", 0) == 0 && m.find("instructions") == std::string::npos; }

struct CellKey {
  std::string clip, codec, measure;
  auto operator<=>(const CellKey&) const = default;
};

struct CellData {
  std::string unit, meter;
  std::vector<double> samples;    // per repetition, per frame; empty for a median-only (old) run
  std::optional<double> median;   // of the samples, or table2.csv's figure
  std::vector<int> rounds;        // per sample, from samples.csv's `round` column; empty when it has none
};

struct Folder {
  bool has_samples = false;
  std::vector<CellKey> order;     // first appearance
  std::map<CellKey, CellData> cells;
  std::map<std::string, std::string> motion_of;            // clip -> motion (table2.csv)
  std::map<std::string, std::map<std::string, std::string>> qcp;  // clip -> QCP column -> value
};

struct Run {
  fs::path dir;
  nlohmann::json machine;
  std::string cpu, commit;
  std::optional<double> tsc_hz;
  std::vector<std::string> folders;
  std::map<std::string, Folder> folder;
  std::map<std::string, nlohmann::json> data;  // clip -> its machine.json data entry
};

const char* kOldCodecs[] = {"mpeg4", "bai8", "bai_packed", "bai_closed"};
const char* kQcpColumns[] = {"bai8_fdf", "bai8_nd", "bai_packed_fdf", "bai_packed_nd", "bai_packed_bits",
                             "bai_closed_fdf", "bai_closed_nd", "bounded_rans_max_error_bound_cm"};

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
  if (s.rfind("tsc", 0) == 0) return "tsc";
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
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    const auto line = static_cast<std::uint64_t>(r + 2);
    CellKey key{t.at(r, "clip"), t.at(r, "codec"), t.at(r, "measure")};
    if (key.clip.empty() || key.codec.empty() || key.measure.empty())
      throw InputError::at_line(file.string(), line, "empty clip, codec or measure");
    auto v = number(t.at(r, "value"));
    if (!v) throw InputError::at_line(file.string(), line, "value '" + t.at(r, "value") + "' is not a finite number");
    if (!f.cells.count(key)) {
      f.order.push_back(key);
      f.cells[key] = {t.at(r, "unit"), t.at(r, "meter"), {}, std::nullopt, {}};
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
  }
  for (auto& [key, d] : f.cells) d.median = median_of(d.samples);
}

// table2.csv of a run made before samples.csv existed: one median per codec and figure.
void read_old_table2(const CsvTable& t, Folder& f) {
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    const std::string clip = t.at(r, "clip");
    for (const char* codec : kOldCodecs) {
      const std::string p = std::string(codec) + "_decode_";
      if (has_column(t, p + "cycles_per_frame") && has_column(t, p + "cycles_source")) {
        const std::string src = t.at(r, p + "cycles_source");
        const std::string meter = meter_of_source(src);
        if (auto v = number(t.at(r, p + "cycles_per_frame")); v && src.rfind("measured:", 0) == 0) {
          if (meter == "tsc") add_cell(f, {clip, codec, kTscMeasure}, {"ticks", meter, {}, v, {}});
          else add_cell(f, {clip, codec, "decode_cycles_per_frame"}, {"cycles", meter, {}, v, {}});
        }
      }
      if (has_column(t, p + "ns_per_frame"))
        if (auto v = number(t.at(r, p + "ns_per_frame")))
          add_cell(f, {clip, codec, "decode_wall_ns_per_frame"}, {"ns", "steady_clock", {}, v, {}});
      if (has_column(t, p + "energy_uJ_per_frame") && has_column(t, p + "energy_source"))
        if (auto v = number(t.at(r, p + "energy_uJ_per_frame")))
          add_cell(f, {clip, codec, "decode_energy_uJ_per_frame"},
                   {"uJ", meter_of_source(t.at(r, p + "energy_source")), {}, v, {}});
    }
  }
}

Run load_run(const fs::path& dir) {
  Run r;
  r.dir = dir;
  const fs::path mj = dir / "machine.json";
  if (!fs::exists(mj)) throw UsageError(dir.string() + " is not a `bapbench tables` folder (no machine.json)");
  try {
    r.machine = nlohmann::json::parse(read_text_file(mj, 1 << 24));
  } catch (const nlohmann::json::exception& e) {
    throw InputError::whole_file(mj.string(), std::string("not valid JSON: ") + e.what());
  }
  // A file of the right syntax but the wrong shape is bad input too, not an internal error.
  const auto& j = r.machine;
  auto bad_shape = [&](const std::string& what) { throw InputError::whole_file(mj.string(), what); };
  if (!j.is_object()) bad_shape("is not a JSON object");
  if (!j.contains("machine") || !j["machine"].is_object() || !j["machine"].contains("cpu") ||
      !j["machine"]["cpu"].is_object())
    bad_shape("has no machine.cpu object");
  if (!j.contains("folders") || !j["folders"].is_array()) bad_shape("has no folders array");
  for (const auto& f : j["folders"])
    if (!f.is_string()) bad_shape("folders holds a non-string entry");
  if (!j.contains("data") || !j["data"].is_array()) bad_shape("has no data array");
  for (const auto& d : j["data"])
    if (!d.is_object() || !d.contains("clip") || !d["clip"].is_string()) bad_shape("data holds an entry without a clip");
  if (!j.contains("git_commit") || !j["git_commit"].is_string()) bad_shape("has no git_commit string");
  if (j["machine"]["cpu"].contains("model_name") && !j["machine"]["cpu"]["model_name"].is_string())
    bad_shape("machine.cpu.model_name is not a string");
  r.cpu = j["machine"]["cpu"].value("model_name", std::string("unknown CPU"));
  r.commit = j["git_commit"].get<std::string>();
  // tsc_hz (top level) since machine.json records it there; tsc.hz before.
  if (j.contains("tsc_hz") && j["tsc_hz"].is_number()) r.tsc_hz = j["tsc_hz"].get<double>();
  else if (j.contains("tsc") && j["tsc"].is_object() && j["tsc"].contains("hz") && j["tsc"]["hz"].is_number())
    r.tsc_hz = j["tsc"]["hz"].get<double>();
  if (r.tsc_hz && !(*r.tsc_hz > 0)) r.tsc_hz.reset();
  for (const auto& d : j["data"]) r.data[d["clip"].get<std::string>()] = d;
  for (const auto& fj : j["folders"]) {
    const std::string name = fj.get<std::string>();
    if (name.empty() || name.find('/') != std::string::npos || name == "..")
      bad_shape("folders holds '" + name + "', not a folder name");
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
        for (const char* q : kQcpColumns)
          if (has_column(*table2, q)) f.qcp[clip][q] = table2->at(row, q);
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
  if (r.folders.empty()) throw InputError::whole_file(mj.string(), "lists no result folders");
  return r;
}

// The between-run spread of every cell, from runs of one binary: per run the log median (TSC ticks in ns),
// and for the measures the probe adjusts also the log of median over the speed probe's median of the same
// clip and meter, the basis that verdict judges. A run whose CPU-time probe in a clip lies kOtherStateProbe
// from the other runs' median ran that clip in another machine state (here: the probe 1.26×, bai8 1.7×):
// that shift is the probe rule's to judge in compare (`unknown`), so the clip's time cells of that run are
// left out of the spread, and `left_out` names them.
struct NoiseKey {
  std::string folder, clip, codec, measure;
  bool adjusted = false;
  auto operator<=>(const NoiseKey&) const = default;
};
using NoiseModel = std::map<NoiseKey, BetweenRunSpread>;

std::optional<double> probe_median(const Folder& f, const std::string& clip, const std::string& probe_measure) {
  auto p = f.cells.find({clip, kSpeedProbe, probe_measure});
  if (p == f.cells.end() || p->second.samples.empty() || !p->second.median || !(*p->second.median > 0)) return std::nullopt;
  return p->second.median;
}

NoiseModel learn_noise(const std::vector<Run>& runs, std::vector<std::string>& left_out) {
  // Which runs' clips ran in another state: the CPU-time probe against the median of the other runs' (of
  // that folder and clip), so that one slow run among four does not move the yardstick.
  const std::string cpu_probe = speed_probe_measure("decode_cpu_ns_per_frame");
  std::set<std::tuple<std::size_t, std::string, std::string>> off;  // (run, folder, clip)
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (const auto& [name, f] : runs[i].folder)
      for (const auto& [key, d] : f.cells) {
        if (key.codec != kSpeedProbe || key.measure != cpu_probe) continue;
        const auto mine = probe_median(f, key.clip, cpu_probe);
        std::vector<double> others;
        for (std::size_t j = 0; j < runs.size(); ++j)
          if (j != i)
            if (auto fo = runs[j].folder.find(name); fo != runs[j].folder.end())
              if (auto m = probe_median(fo->second, key.clip, cpu_probe)) others.push_back(*m);
        if (!mine || others.empty()) continue;
        const double ratio = *mine / median_of(others);
        if (std::fabs(std::log(ratio)) <= std::log1p(kOtherStateProbe)) continue;
        off.insert({i, name, key.clip});
        left_out.push_back(fmt::format("{} {}/ {} (probe {:.3f}× the others')", runs[i].dir.string(), name, key.clip, ratio));
      }
  std::map<NoiseKey, std::vector<double>> logs;
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (const auto& [name, f] : runs[i].folder)
      for (const auto& [key, d] : f.cells) {
        const Run& r = runs[i];
        if (d.samples.empty() || !d.median || !(*d.median > 0)) continue;
        if (adjustable(key.measure) && off.count({i, name, key.clip})) continue;
        double m = *d.median;
        if (is_tsc_measure(key.measure)) {
          if (!r.tsc_hz) continue;
          m = m / *r.tsc_hz * 1e9;
        }
        logs[{name, key.clip, key.codec, key.measure, false}].push_back(std::log(m));
        if (!adjustable(key.measure)) continue;
        if (auto p = probe_median(f, key.clip, speed_probe_measure(key.measure)))
          logs[{name, key.clip, key.codec, key.measure, true}].push_back(std::log(*d.median / *p));
      }
  NoiseModel out;
  for (const auto& [k, v] : logs)
    if (v.size() >= 2) out[k] = between_run_spread(v);
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::string fmt_ci(const std::optional<double>& v) { return v ? fmt::format("{:.3f}", *v) : std::string("n/a"); }

std::string short_commit(const std::string& c) { return c.size() > 12 && c.find('-') > 12 ? c.substr(0, 12) : c; }

// The codec a QCP column belongs to ("bai_packed_nd" -> "bai_packed").
// The samples.csv codec a QCP column belongs to: bai8_nd -> bai8; bounded-rans' chosen bound -> bounded-rans.
std::string qcp_codec(const std::string& column) {
  if (column.rfind("bounded_rans_", 0) == 0) return "bounded-rans";
  return column.substr(0, column.rfind('_'));
}

// A shift every codec shares is the machine's (frequency, co-tenants of a VM), not any one codec's: within a
// run the intervals cannot see it. When at least 4 decode cells of one measure have a verdict and 3 in 4 of
// them move the same way, say so, with the median ratio, so a reader does not take it for a code change.
void note_common_shift(Comparison& out, std::size_t first, const std::string& folder, const std::string& run_b,
                       double threshold) {
  std::map<std::string, std::vector<const CompareCell*>> by_measure;
  for (std::size_t i = first; i < out.cells.size(); ++i)
    if (out.cells[i].measure.rfind("decode_", 0) == 0 && out.cells[i].ratio &&
        out.cells[i].verdict != Verdict::unknown && out.cells[i].basis == "raw")
      by_measure[out.cells[i].measure].push_back(&out.cells[i]);
  for (const auto& [measure, cells] : by_measure) {
    if (cells.size() < 4) continue;
    std::size_t slower = 0, faster = 0;
    std::vector<double> ratios;
    for (const CompareCell* c : cells) {
      slower += c->verdict == Verdict::slower;
      faster += c->verdict == Verdict::faster;
      ratios.push_back(*c->ratio);
    }
    const std::size_t moved = std::max(slower, faster);
    std::nth_element(ratios.begin(), ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2), ratios.end());
    const double median = ratios[ratios.size() / 2];
    if (4 * moved < 3 * cells.size() || std::fabs(std::log(median)) <= std::log1p(threshold)) continue;
    out.notes.push_back(fmt::format(
        "{}/ {} in {}: {} of {} cells are {} (median ratio {:.3f}): a shift common to every codec is the machine's "
        "(frequency, a VM's co-tenants) more likely than the code's; rerun A and B back to back and compare again "
        "(runs that both timed the speed probe on one CPU type are judged on probe-adjusted ratios)",
        folder, measure, run_b, moved, cells.size(), slower > faster ? "slower" : "faster", median));
  }
}

void compare_pair(const Run& a, const Run& b, const CompareOptions& opt, const NoiseModel* noise, Comparison& out) {
  const std::string A = a.dir.string(), B = b.dir.string();
  if (a.commit != b.commit)
    out.notes.push_back(fmt::format("different commits: {} is {}, {} is {}; the ratios include the code change", A,
                                    short_commit(a.commit), B, short_commit(b.commit)));
  for (const Run* r : {&a, &b})
    if (r->commit.ends_with("-dirty"))
      out.notes.push_back(fmt::format("{} was built from a tree with uncommitted changes", r->dir.string()));
  if (a.cpu != b.cpu) out.notes.push_back(fmt::format("different CPUs: {} on {}, {} on {}", A, a.cpu, B, b.cpu));

  // Data: a clip both runs hold must be the same bytes.
  std::vector<std::string> clips_only_a, clips_only_b;
  for (const auto& [clip, da] : a.data) {
    auto it = b.data.find(clip);
    if (it == b.data.end()) {
      clips_only_a.push_back(clip);
      continue;
    }
    for (const char* h : {"xxh64", "asf_xxh64"})
      if (da.contains(h) && it->second.contains(h) && da[h] != it->second[h])
        throw UsageError(fmt::format("clip {} differs between {} and {} ({} {} against {}): compare runs on the same data",
                                     clip, A, B, h, da[h].dump(), it->second[h].dump()));
  }
  for (const auto& [clip, db] : b.data)
    if (!a.data.count(clip)) clips_only_b.push_back(clip);
  if (!clips_only_a.empty()) out.notes.push_back(fmt::format("left out, only in {}: clips {}", A, join(clips_only_a)));
  if (!clips_only_b.empty()) out.notes.push_back(fmt::format("left out, only in {}: clips {}", B, join(clips_only_b)));

  for (const auto& name : a.folders)
    if (!b.folder.count(name)) out.notes.push_back(fmt::format("left out, only in {}: folder {}/", A, name));
  for (const auto& name : b.folders)
    if (!a.folder.count(name)) out.notes.push_back(fmt::format("left out, only in {}: folder {}/", B, name));

  for (const auto& name : a.folders) {
    auto fb_it = b.folder.find(name);
    if (fb_it == b.folder.end()) continue;
    const Folder& fa = a.folder.at(name);
    const Folder& fb = fb_it->second;
    const bool medians_only = !fa.has_samples || !fb.has_samples;
    if (medians_only) {
      std::vector<std::string> old;
      if (!fa.has_samples) old.push_back(A);
      if (!fb.has_samples) old.push_back(B);
      out.notes.push_back(fmt::format("{}/: no samples.csv in {} (made before samples were kept): medians only, verdict unknown",
                                      name, join(old, " and ")));
    }
    // QCPs: a different point is a different workload; say so on the cells it touches.
    std::map<std::pair<std::string, std::string>, std::string> qcp_note;  // (clip, codec) -> note
    for (const auto& [clip, qa] : fa.qcp) {
      auto qb = fb.qcp.find(clip);
      if (qb == fb.qcp.end()) continue;
      for (const auto& [col, va] : qa) {
        auto vb = qb->second.find(col);
        if (vb == qb->second.end() || vb->second == va) continue;
        std::string& n = qcp_note[{clip, qcp_codec(col)}];
        n += fmt::format("{}{} {} vs {}", n.empty() ? "different QCPs: " : ", ", col, va, vb->second);
      }
    }
    for (const auto& [k, n] : qcp_note) out.notes.push_back(fmt::format("{}/{} {}: {}", name, k.first, k.second, n));

    // The speed probe of each clip and measure, both runs' samples (TSC ticks in ns), tested once.
    const bool want_adjust = opt.adjust == ProbeAdjust::always || (opt.adjust == ProbeAdjust::automatic && a.cpu == b.cpu);
    struct Probe {
      ShiftTest test;
      std::vector<double> a, b;  // samples, TSC ticks in ns
      std::vector<int> rounds_a, rounds_b;
    };
    std::map<std::pair<std::string, std::string>, std::optional<Probe>> probe_tests;
    auto probe_test = [&](const std::string& clip, const std::string& measure) -> const std::optional<Probe>& {
      const std::string pm = speed_probe_measure(measure);
      auto [it, fresh] = probe_tests.try_emplace({clip, pm});
      if (!fresh || medians_only) return it->second;
      auto pa = fa.cells.find({clip, kSpeedProbe, pm}), pb = fb.cells.find({clip, kSpeedProbe, pm});
      if (pa == fa.cells.end() || pb == fb.cells.end()) return it->second;
      Probe p{{}, pa->second.samples, pb->second.samples, pa->second.rounds, pb->second.rounds};
      if (is_tsc_measure(pm)) {
        if (!a.tsc_hz || !b.tsc_hz) return it->second;
        for (double& v : p.a) v = v / *a.tsc_hz * 1e9;
        for (double& v : p.b) v = v / *b.tsc_hz * 1e9;
      }
      try {
        if (!p.a.empty() && !p.b.empty()) {
          p.test = shift_test(p.a, p.b, opt.confidence);
          widen_by_rounds(p.test, p.a, p.rounds_a, p.b, p.rounds_b, opt.confidence);
          it->second = std::move(p);
        }
      } catch (const std::invalid_argument&) {
      }
      return it->second;
    };
    std::set<std::string> clips_unadjusted;  // decode cells left raw for want of probe samples
    std::vector<std::string> cells_only_a, cells_only_b;
    const std::size_t first_cell = out.cells.size();
    for (const CellKey& key : fa.order) {
      auto cb_it = fb.cells.find(key);
      if (cb_it == fb.cells.end()) {
        if (b.data.count(key.clip))  // a clip B lacks altogether is named once, above
          cells_only_a.push_back(fmt::format("{} {} {}", key.clip, key.codec, key.measure));
        continue;
      }
      CellData ca = fa.cells.at(key), cb = cb_it->second;
      CompareCell c;
      c.folder = name;
      c.clip = key.clip;
      auto m = fa.motion_of.find(key.clip);
      c.motion = m != fa.motion_of.end() ? m->second : "";
      c.codec = key.codec;
      c.measure = key.measure;
      c.run_b = B;
      c.unit = ca.unit;
      c.meter = ca.meter == cb.meter ? ca.meter : ca.meter + " vs " + cb.meter;
      std::vector<std::string> notes;
      if (auto q = qcp_note.find({key.clip, key.codec}); q != qcp_note.end()) notes.push_back(q->second);
      if (ca.meter != cb.meter) notes.push_back("different meters");
      bool comparable = true;
      if (is_tsc_measure(key.measure)) {
        // Ticks of two TSCs are different units: seconds are not.
        if (!a.tsc_hz || !b.tsc_hz) {
          notes.push_back(fmt::format("no tsc_hz in {}/machine.json: TSC ticks cannot be converted to seconds",
                                      !a.tsc_hz ? A : B));
          comparable = false;
        } else {
          for (auto* d : {&ca, &cb}) {
            const double hz = d == &ca ? *a.tsc_hz : *b.tsc_hz;
            for (double& v : d->samples) v = v / hz * 1e9;
            if (d->median) *d->median = *d->median / hz * 1e9;
          }
          c.unit = "ns";
          // Two calibrations of one TSC differ in the last digits; only a real difference is worth a word.
          notes.push_back(std::fabs(*a.tsc_hz - *b.tsc_hz) <= 1e-3 * *a.tsc_hz
                              ? fmt::format("TSC ticks at {:.4g} GHz, in ns", *a.tsc_hz / 1e9)
                              : fmt::format("TSC rates differ ({:.0f} Hz and {:.0f} Hz): ticks converted to ns",
                                            *a.tsc_hz, *b.tsc_hz));
        }
      } else if (ca.unit != cb.unit) {
        notes.push_back(fmt::format("units differ ({} vs {})", ca.unit, cb.unit));
        comparable = false;
      }
      c.n_a = ca.samples.size();
      c.n_b = cb.samples.size();
      if (comparable) {
        c.median_a = ca.median;
        c.median_b = cb.median;
        if (!medians_only && !ca.samples.empty() && !cb.samples.empty()) {
          try {
            ShiftTest t = shift_test(ca.samples, cb.samples, opt.confidence);
            widen_by_rounds(t, ca.samples, ca.rounds, cb.samples, cb.rounds, opt.confidence);
            // Widens the interval the verdict judges by the noise runs' shift between runs of this cell, on
            // that basis; noise_factor stays empty when the noise runs lack it.
            auto widen_by_noise = [&](std::optional<double>& lo, std::optional<double>& hi, double estimate,
                                      bool adjusted) {
              if (!noise) return;
              auto it = noise->find({name, key.clip, key.codec, key.measure, adjusted});
              if (it == noise->end()) return;
              const double half = between_run_half_width(it->second, opt.confidence);
              widen_interval(lo, hi, estimate, half);
              c.noise_runs = it->second.runs;
              c.noise_factor = std::exp(half);
            };
            c.rounds_a = t.rounds_a;
            c.rounds_b = t.rounds_b;
            c.ratio = t.hl_ratio;
            c.median_ratio = t.ratio;
            c.ci_low = t.ci_low;
            c.ci_high = t.ci_high;
            c.p_value = t.p_value;
            c.verdict = verdict_of(t, opt.threshold);
            c.basis = "raw";
            if (want_adjust && adjustable(key.measure)) {
              if (const auto& p = probe_test(key.clip, key.measure)) {
                // The quotient of the two ratios, its interval from both (independent errors). With
                // rounds, also each sample over its own round's probe median (probe and decode timed at
                // the same moment): its estimate is the ratio, and the interval the wider of the two,
                // since the probe follows the machine only in part (a slow state cost MPEG-4 1.7×, the
                // probe 1.19×).
                AdjustedRatio adj = adjust_by(t, p->test);
                const auto ra = relative_by_round(ca.samples, ca.rounds, p->a, p->rounds_a);
                const auto rb = relative_by_round(cb.samples, cb.rounds, p->b, p->rounds_b);
                if (ra && rb && adj.ci_low && adj.ci_high) {
                  ShiftTest rel = shift_test(*ra, *rb, opt.confidence);
                  widen_by_rounds(rel, *ra, ca.rounds, *rb, cb.rounds, opt.confidence);
                  if (rel.ci_low && rel.ci_high) {
                    const double lo = std::max(rel.hl_ratio / *rel.ci_low, adj.ratio / *adj.ci_low);
                    const double hi = std::max(*rel.ci_high / rel.hl_ratio, *adj.ci_high / adj.ratio);
                    adj = {rel.hl_ratio, rel.hl_ratio / lo, rel.hl_ratio * hi};
                  }
                }
                widen_by_noise(adj.ci_low, adj.ci_high, adj.ratio, true);
                c.probe_ratio = p->test.hl_ratio;
                c.adjusted_ratio = adj.ratio;
                c.adjusted_ci_low = adj.ci_low;
                c.adjusted_ci_high = adj.ci_high;
                c.verdict = verdict_of(adj.ci_low, adj.ci_high, opt.threshold);
                c.basis = "adjusted";
                // Where the machine itself changed speed, dividing by the probe is not enough: decoders
                // respond to it by different amounts (between two runs on this VM whose native folder
                // ran in a slow state, the probe moved 1.17-1.21x, MPEG-4 1.48-1.66x, bai8 1.08-1.11x,
                // so up to 3x the probe's log shift). Then only an interval beyond that is a verdict.
                const double probe_shift = std::fabs(std::log(p->test.hl_ratio));
                if (probe_shift > std::log1p(opt.threshold)) {
                  const double allowed = std::log1p(opt.threshold) + kProbeSensitivity * probe_shift;
                  if (c.verdict != Verdict::unknown &&
                      verdict_beyond(adj.ci_low, adj.ci_high, allowed) == Verdict::same) {
                    c.verdict = Verdict::unknown;
                    notes.push_back(fmt::format(
                        "the machine changed speed (speed probe {:.3f} in this clip): a ratio within {:.3f}..{:.3f} "
                        "cannot be told from it; rerun A and B back to back",
                        p->test.hl_ratio, std::exp(-allowed), std::exp(allowed)));
                  }
                }
              } else {
                clips_unadjusted.insert(key.clip);
              }
            }
            const bool adjusted = c.basis == "adjusted";
            if (!adjusted) {
              widen_by_noise(c.ci_low, c.ci_high, t.hl_ratio, false);
              if (c.noise_factor) c.verdict = verdict_of(c.ci_low, c.ci_high, opt.threshold);
            }
            if (noise && !c.noise_factor) {
              // Judged without the between-run spread, which a reader given noise runs would assume.
              notes.push_back(fmt::format("not in the noise runs{}: interval from these two runs alone",
                                          adjusted ? " (probe-adjusted)" : ""));
            }
            const auto judged_low = adjusted ? c.adjusted_ci_low : c.ci_low;
            const auto judged_high = adjusted ? c.adjusted_ci_high : c.ci_high;
            if (c.verdict == Verdict::same && excludes_one_within_floor(judged_low, judged_high, opt.threshold))
              notes.push_back(fmt::format(
                  "the {} interval [{:.4f}, {:.4f}] excludes 1 but reaches within the {:g} % noise floor: a shift "
                  "that small is not claimed",
                  adjusted ? "adjusted" : "ratio's", *judged_low, *judged_high, opt.threshold * 100));
            if (!t.ci_low)
              notes.push_back(fmt::format("{} against {} samples: too few for a {:.0f} % interval", c.n_a, c.n_b,
                                          opt.confidence * 100));
          } catch (const std::invalid_argument&) {
            notes.push_back("samples not all positive: no ratio");
          }
        } else if (ca.median && cb.median && *ca.median > 0 && *cb.median > 0) {
          c.ratio = c.median_ratio = *cb.median / *ca.median;
          notes.push_back("medians only: no samples");
        }
      }
      c.note = join(notes, "; ");
      out.cells.push_back(std::move(c));
    }
    for (const CellKey& key : fb.order)
      if (!fa.cells.count(key) && a.data.count(key.clip)) cells_only_b.push_back(fmt::format("{} {} {}", key.clip, key.codec, key.measure));
    if (want_adjust) {
      std::vector<std::string> moved;
      for (const auto& [k, p] : probe_tests)
        if (p && k.second == "probe_cpu_ns_per_pass")
          moved.push_back(fmt::format("{} {:.3f} [{}, {}]", k.first, p->test.hl_ratio, fmt_ci(p->test.ci_low),
                                      fmt_ci(p->test.ci_high)));
      if (!moved.empty())
        out.notes.push_back(fmt::format(
            "{}/ in {}: verdicts judge each ratio divided by the speed probe's of the same clip and meter (the "
            "machine's own change, which A B C interleaving within one run cannot see); probe CPU-time B/A: {}",
            name, B, join(moved)));
      if (!clips_unadjusted.empty())
        out.notes.push_back(fmt::format("{}/ in {}: no speed-probe samples on both sides for clips {} (a run made before "
                                        "the probe): their verdicts judge raw ratios",
                                        name, B, join({clips_unadjusted.begin(), clips_unadjusted.end()})));
    } else if (opt.adjust == ProbeAdjust::automatic && a.cpu != b.cpu) {
      out.notes.push_back(fmt::format("{}/ in {}: different CPU types, so verdicts judge raw ratios (the speed probe "
                                      "would divide away the CPUs' difference; --adjust always to divide anyway)",
                                      name, B));
    }
    note_common_shift(out, first_cell, name, B, opt.threshold);
    if (!cells_only_a.empty())
      out.notes.push_back(fmt::format("left out, only in {}: {}/ {}", A, name, join(cells_only_a)));
    if (!cells_only_b.empty())
      out.notes.push_back(fmt::format("left out, only in {}: {}/ {}", B, name, join(cells_only_b)));
  }
}

std::string fmt_opt(const std::optional<double>& v, int precision = 4) {
  return v ? format_number(*v, precision) : std::string("n/a");
}

std::string fmt_cost(const std::optional<double>& v) {
  if (!v) return "n/a";
  return std::fabs(*v) >= 100 ? fmt::format("{:.0f}", *v) : fmt::format("{:.4g}", *v);
}

}  // namespace

Comparison compare_runs(const std::vector<fs::path>& dirs, const CompareOptions& options) {
  if (dirs.size() < 2) throw UsageError("compare needs at least two run folders");
  if (!(options.threshold >= 0) || !std::isfinite(options.threshold))
    throw UsageError("--threshold must be a non-negative fraction (0.03 = 3 %)");
  std::vector<Run> runs;
  for (const auto& d : dirs) runs.push_back(load_run(d));
  Comparison out;
  std::optional<NoiseModel> noise;
  if (!options.noise_runs.empty()) {
    if (options.noise_runs.size() < 2) throw UsageError("--noise-runs needs at least two runs of one binary");
    std::vector<Run> aa;
    for (const auto& d : options.noise_runs) {
      std::error_code ec;
      const fs::path nd = fs::weakly_canonical(d, ec);
      for (const auto& r : dirs)
        if (nd == fs::weakly_canonical(r, ec))
          throw UsageError(fmt::format("noise run {} is also compared: the spread must come from other runs", d.string()));
      aa.push_back(load_run(d));
      out.noise_runs.push_back(d.string());
    }
    for (const Run& r : aa) {
      if (r.commit != aa.front().commit)
        throw UsageError(fmt::format("noise runs must be of one binary: {} is {}, {} is {}", aa.front().dir.string(),
                                     short_commit(aa.front().commit), r.dir.string(), short_commit(r.commit)));
      if (r.cpu != runs.front().cpu)
        throw UsageError(fmt::format("noise run {} ran on {}, not on {} as {}: its spread is another machine's",
                                     r.dir.string(), r.cpu, runs.front().cpu, runs.front().dir.string()));
    }
    std::vector<std::string> left_out;
    noise = learn_noise(aa, left_out);
    if (!left_out.empty())
      out.notes.push_back(fmt::format("noise runs left out where their speed probe lay {:g} % or more from the other "
                                      "runs' median (another machine state, which the probe rule judges): {}",
                                      kOtherStateProbe * 100, join(left_out, "; ")));
    out.notes.push_back(fmt::format(
        "intervals widened by the spread between {} runs of commit {} ({}): t({}) · √2 · their log medians' standard "
        "deviation, per cell, in quadrature",
        aa.size(), short_commit(aa.front().commit), join(out.noise_runs), aa.size() - 1));
  }
  out.run_a = runs.front().dir.string();
  out.threshold = options.threshold;
  out.confidence = options.confidence;
  out.adjust = options.adjust == ProbeAdjust::always ? "always" : options.adjust == ProbeAdjust::never ? "never" : "automatic";
  for (std::size_t i = 1; i < runs.size(); ++i) {
    out.runs_b.push_back(runs[i].dir.string());
    compare_pair(runs.front(), runs[i], options, noise ? &*noise : nullptr, out);
  }
  return out;
}

CsvTable Comparison::table() const {
  CsvTable t({"folder", "clip", "motion", "codec", "measure", "unit", "meter", "n_a", "n_b", "median_a", "median_b",
              "median_ratio", "ratio", "ratio_ci_low", "ratio_ci_high", "p_value", "rounds_a", "rounds_b", "probe_ratio", "adjusted_ratio",
              "adjusted_ci_low", "adjusted_ci_high", "basis", "noise_runs", "noise_factor", "verdict", "note", "run_a", "run_b"});
  for (const auto& c : cells) {
    t.cell(c.folder).cell(c.clip).cell(c.motion).cell(c.codec).cell(c.measure).cell(c.unit).cell(c.meter);
    t.cell_int(static_cast<long long>(c.n_a)).cell_int(static_cast<long long>(c.n_b));
    t.cell(c.median_a, 4).cell(c.median_b, 4).cell(c.median_ratio, 6).cell(c.ratio, 6).cell(c.ci_low, 6).cell(c.ci_high, 6).cell(c.p_value, 6);
    t.cell_int(static_cast<long long>(c.rounds_a)).cell_int(static_cast<long long>(c.rounds_b));
    t.cell(c.probe_ratio, 6).cell(c.adjusted_ratio, 6).cell(c.adjusted_ci_low, 6).cell(c.adjusted_ci_high, 6).cell(c.basis);
    t.cell_int(static_cast<long long>(c.noise_runs)).cell(c.noise_factor, 6);
    t.cell(std::string(to_string(c.verdict))).cell(c.note).cell(run_a).cell(c.run_b);
    t.end_row();
  }
  return t;
}

nlohmann::json Comparison::json() const {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) -> json { return v ? json(*v) : json(nullptr); };
  json cj = json::array();
  for (const auto& c : cells)
    cj.push_back({{"folder", c.folder}, {"clip", c.clip}, {"motion", c.motion}, {"codec", c.codec},
                  {"measure", c.measure}, {"unit", c.unit}, {"meter", c.meter}, {"n_a", c.n_a}, {"n_b", c.n_b},
                  {"median_a", opt(c.median_a)}, {"median_b", opt(c.median_b)}, {"median_ratio", opt(c.median_ratio)}, {"ratio", opt(c.ratio)},
                  {"ratio_ci_low", opt(c.ci_low)}, {"ratio_ci_high", opt(c.ci_high)}, {"p_value", opt(c.p_value)},
                  {"rounds_a", c.rounds_a}, {"rounds_b", c.rounds_b}, {"probe_ratio", opt(c.probe_ratio)}, {"adjusted_ratio", opt(c.adjusted_ratio)},
                  {"adjusted_ci_low", opt(c.adjusted_ci_low)}, {"adjusted_ci_high", opt(c.adjusted_ci_high)}, {"basis", c.basis},
                  {"noise_runs", c.noise_runs}, {"noise_factor", opt(c.noise_factor)}, {"verdict", std::string(to_string(c.verdict))}, {"note", c.note}, {"run_b", c.run_b}});
  return {{"run_a", run_a},
          {"runs_b", runs_b},
          {"threshold", threshold},
          {"confidence", confidence},
          {"adjust", adjust},
          {"noise_runs", noise_runs},
          {"method", "Mann-Whitney U test (two-sided) and Hodges-Lehmann/Moses interval on log values; "
                     "ratio = Hodges-Lehmann B/A (median of all pairwise ratios); median_ratio = median B / median A; "
                     "adjusted_ratio = ratio / the speed probe's ratio (same clip and meter), its interval from both "
                     "(log half-widths in quadrature); basis says which the verdict judged; where both runs timed decodes in "
                     "rounds, the intervals add the Student-t half-width of the rounds' log medians in quadrature; with noise_runs "
                     "(runs of one binary), also t(K-1) * sqrt(2) * the standard deviation of their log medians of the cell "
                     "(noise_factor = exp of it)"},
          {"notes", notes},
          {"cells", cj}};
}

std::string Comparison::markdown() const {
  std::string o = fmt::format("# compare: B / A, A = `{}`\n\n", run_a);
  o += fmt::format("Verdict `faster`/`slower` only when the whole {:.0f} % interval lies beyond the {:.1f} % noise "
                   "floor; ratio = Hodges–Lehmann B/A (the median of all pairwise ratios b/a), whose interval it is; "
                   "adjusted = ratio / the speed probe's ratio (same clip and meter), which the verdict judges where "
                   "given.\n\n",
                   confidence * 100, threshold * 100);
  if (!noise_runs.empty())
    o += "Each interval is widened first by the between-run spread of the noise runs (`between runs`: the factor "
         "exp(t · √2 · sd) applied on the log scale, in quadrature).\n\n";
  for (const auto& n : notes) o += "- " + n + "\n";
  if (!notes.empty()) o += "\n";
  const bool aa = !noise_runs.empty();
  o += "| folder | motion | codec | measure | unit | n A/B | median A | median B | ratio | 95 % CI | p | probe | adjusted "
       "| adjusted 95 % CI |";
  o += aa ? " between runs | verdict | note |\n" : " verdict | note |\n";
  o += aa ? "|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---:|---|---|\n"
          : "|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---|---|\n";
  for (const auto& c : cells) {
    o += fmt::format("| {} | {} | {} | {} | {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} |", c.folder,
                     c.motion.empty() ? c.clip : c.motion, c.codec, c.measure, c.unit, c.n_a, c.n_b,
                     fmt_cost(c.median_a), fmt_cost(c.median_b), fmt_opt(c.ratio),
                     c.ci_low ? fmt::format("[{}, {}]", fmt_opt(c.ci_low), fmt_opt(c.ci_high)) : std::string("n/a"),
                     c.p_value ? fmt::format("{:.2g}", *c.p_value) : std::string("n/a"),
                     c.probe_ratio ? fmt_opt(c.probe_ratio) : std::string("–"),
                     c.adjusted_ratio ? fmt_opt(c.adjusted_ratio) : std::string("–"),
                     c.adjusted_ci_low ? fmt::format("[{}, {}]", fmt_opt(c.adjusted_ci_low), fmt_opt(c.adjusted_ci_high))
                                       : std::string("–"));
    if (aa) o += fmt::format(" {} |", c.noise_factor ? "×" + fmt_opt(c.noise_factor, 3) : std::string("–"));
    o += fmt::format(" {} | {} |\n", to_string(c.verdict), c.note);
  }
  return o;
}

std::string Comparison::text() const {
  std::string o;
  o += fmt::format("A = {}\n", run_a);
  for (const auto& b : runs_b) o += fmt::format("B = {}\n", b);
  for (const auto& n : notes) o += "note: " + n + "\n";
  auto interval = [](const std::optional<double>& lo, const std::optional<double>& hi) {
    return lo ? fmt::format("[{}, {}]", fmt_opt(lo, 3), fmt_opt(hi, 3)) : std::string("n/a");
  };
  o += fmt::format("{:<7} {:<13} {:<12} {:<30} {:>11} {:>11} {:>7} {:>15} {:>7} {:>15}  {}\n", "folder", "motion",
                   "codec", "measure", "median A", "median B", "ratio", "95% CI", "adj", "adj 95% CI", "verdict");
  for (const auto& c : cells)
    o += fmt::format("{:<7} {:<13} {:<12} {:<30} {:>11} {:>11} {:>7} {:>15} {:>7} {:>15}  {}\n", c.folder,
                     c.motion.empty() ? c.clip : c.motion, c.codec, c.measure, fmt_cost(c.median_a),
                     fmt_cost(c.median_b), fmt_opt(c.ratio, 3), interval(c.ci_low, c.ci_high),
                     c.adjusted_ratio ? fmt_opt(c.adjusted_ratio, 3) : std::string("-"),
                     c.adjusted_ratio ? interval(c.adjusted_ci_low, c.adjusted_ci_high) : std::string("-"),
                     to_string(c.verdict));
  return o;
}

}  // namespace bap::report
