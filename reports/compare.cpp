// bapbench compare, the judging: every cell of each later run against the first, its interval widened by
// rounds and noise runs, divided by the speed probe where that applies, and its verdict. Loading is
// compare_load.cpp's, formatting compare_format.cpp's.
#include "reports/compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "base/error.h"
#include "reports/compare_load.h"
#include "reports/study.h"

namespace bap::report {
namespace fs = std::filesystem;

namespace {

using compare_load::CellData;
using compare_load::CellKey;
using compare_load::Folder;
using compare_load::is_tsc_measure;
using compare_load::load_run;
using compare_load::Run;

// How far a decoder's log shift may exceed the speed probe's when the machine changes state (measured
// up to 3x on this project's VM; see the verdict rule in compare_pair).
constexpr double kProbeSensitivity = 3.0;

// A noise run whose speed probe lies this far from the other noise runs' ran in another machine state,
// not in the spread between runs: here the probe moved up to 4.5 % between runs in one state, and
// 1.17–1.26× into the VM's slow one.
constexpr double kOtherStateProbe = 0.10;

// Instruction counts do not move with the machine's speed: the probe adjusts time and cycles only.
bool adjustable(const std::string& m) { return m.rfind("decode_", 0) == 0 && m.find("instructions") == std::string::npos; }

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

// The samples.csv stream a <prefix>_settings column belongs to: the codec whose label, '-' as '_', is the prefix.
std::string qcp_codec(const std::string& column, const compare_load::Folder& f) {
  std::string prefix = column.substr(0, column.size() - std::string(compare_load::kSettingsSuffix).size());
  for (const auto& key : f.order) {
    std::string p = key.codec;
    std::replace(p.begin(), p.end(), '-', '_');
    if (p == prefix) return key.codec;
  }
  return prefix;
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

// The state rule: a cell whose runs were timed in different machine states gets no verdict, with the
// signals and both values in its note. `unknown_by` counts the cells per signal, for the run's note.
void judge_state(CompareCell& c, const CellData& ca, const CellData& cb, std::vector<std::string>& notes,
                 std::map<std::string, std::size_t>& unknown_by) {
  c.state_a = summarize_state(ca.state);
  c.state_b = summarize_state(cb.state);
  const std::vector<StateDifference> diffs = state_differences(c.state_a, c.state_b);
  if (diffs.empty()) return;
  std::vector<std::string> texts;
  for (const auto& d : diffs) {
    c.state_differs.push_back(d.signal);
    texts.push_back(d.text());
    ++unknown_by[d.signal];
  }
  notes.push_back("the machine's state differs between the runs (" + join(texts, "; ") +
                  "): a shift may be the machine's, so no verdict; rerun both in one state");
  c.verdict = Verdict::unknown;
}

// The notes on the two runs as wholes: commits, CPUs, and the clips and folders only one holds (a clip both
// hold must be the same bytes).
void note_runs(const Run& a, const Run& b, Comparison& out) {
  const std::string A = a.dir.string(), B = b.dir.string();
  if (a.commit != b.commit)
    out.notes.push_back(fmt::format("different commits: {} is {}, {} is {}; the ratios include the code change", A,
                                    short_commit(a.commit), B, short_commit(b.commit)));
  for (const Run* r : {&a, &b})
    if (r->commit.ends_with("-dirty"))
      out.notes.push_back(fmt::format("{} was built from a tree with uncommitted changes", r->dir.string()));
  if (a.cpu != b.cpu) out.notes.push_back(fmt::format("different CPUs: {} on {}, {} on {}", A, a.cpu, B, b.cpu));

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
}

// The speed probe of one clip and measure, both runs' samples (TSC ticks in ns), tested once.
struct Probe {
  ShiftTest test;
  std::vector<double> a, b;  // samples, TSC ticks in ns
  std::vector<int> rounds_a, rounds_b;
};

// One folder both runs hold, while its cells are judged.
struct FolderPair {
  const Run& a;
  const Run& b;
  std::string A, B, name;
  const Folder& fa;
  const Folder& fb;
  const CompareOptions& opt;
  const NoiseModel* noise;
  bool medians_only = false, want_adjust = false;
  std::map<std::pair<std::string, std::string>, std::string> qcp_note = {};  // (clip, codec) -> note
  std::map<std::pair<std::string, std::string>, std::optional<Probe>> probe_tests = {};
  std::set<std::string> clips_unadjusted = {};            // decode cells left raw for want of probe samples
  std::map<std::string, std::size_t> state_unknown = {};  // signal -> cells made unknown by it

  const std::optional<Probe>& probe(const std::string& clip, const std::string& measure) {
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
  }
};

// The folder's notes before its cells: medians only, different QCPs (a different point is a different
// workload, noted on the cells it touches), runs without the machine's state.
void note_folder_inputs(FolderPair& f, Comparison& out) {
  if (f.medians_only) {
    std::vector<std::string> old;
    if (!f.fa.has_samples) old.push_back(f.A);
    if (!f.fb.has_samples) old.push_back(f.B);
    out.notes.push_back(fmt::format("{}/: no samples.csv in {} (made before samples were kept): medians only, verdict unknown",
                                    f.name, join(old, " and ")));
  }
  for (const auto& [clip, qa] : f.fa.qcp) {
    auto qb = f.fb.qcp.find(clip);
    if (qb == f.fb.qcp.end()) continue;
    for (const auto& [col, va] : qa) {
      auto vb = qb->second.find(col);
      if (vb == qb->second.end() || vb->second == va) continue;
      std::string& n = f.qcp_note[{clip, qcp_codec(col, f.fa)}];
      n += fmt::format("{}{} {} vs {}", n.empty() ? "different QCPs: " : ", ", col, va, vb->second);
    }
  }
  for (const auto& [k, n] : f.qcp_note) out.notes.push_back(fmt::format("{}/{} {}: {}", f.name, k.first, k.second, n));
  if (!f.medians_only && (!f.fa.has_state || !f.fb.has_state)) {
    std::vector<std::string> without;
    if (!f.fa.has_state) without.push_back(f.A);
    if (!f.fb.has_state) without.push_back(f.B);
    out.notes.push_back(fmt::format("{}/: no machine state in {} (a run made before samples.csv recorded it): "
                                    "cells judged without the state rule",
                                    f.name, join(without, " and ")));
  }
}

// TSC ticks of two machines are different units, seconds are not: converts both cells to ns. False when the
// two cells cannot be compared (no TSC rate, or other units).
bool to_common_unit(const FolderPair& f, const CellKey& key, CellData& ca, CellData& cb, CompareCell& c,
                    std::vector<std::string>& notes) {
  if (is_tsc_measure(key.measure)) {
    if (!f.a.tsc_hz || !f.b.tsc_hz) {
      notes.push_back(fmt::format("no tsc_hz in {}/machine.json: TSC ticks cannot be converted to seconds",
                                  !f.a.tsc_hz ? f.A : f.B));
      return false;
    }
    for (auto* d : {&ca, &cb}) {
      const double hz = d == &ca ? *f.a.tsc_hz : *f.b.tsc_hz;
      for (double& v : d->samples) v = v / hz * 1e9;
      if (d->median) *d->median = *d->median / hz * 1e9;
    }
    c.unit = "ns";
    // Two calibrations of one TSC differ in the last digits; only a real difference is worth a word.
    notes.push_back(std::fabs(*f.a.tsc_hz - *f.b.tsc_hz) <= 1e-3 * *f.a.tsc_hz
                        ? fmt::format("TSC ticks at {:.4g} GHz, in ns", *f.a.tsc_hz / 1e9)
                        : fmt::format("TSC rates differ ({:.0f} Hz and {:.0f} Hz): ticks converted to ns", *f.a.tsc_hz,
                                      *f.b.tsc_hz));
    return true;
  }
  if (ca.unit != cb.unit) {
    notes.push_back(fmt::format("units differ ({} vs {})", ca.unit, cb.unit));
    return false;
  }
  return true;
}

// Widens [lo, hi] by the noise runs' shift between runs of this cell, on that basis; noise_factor stays
// empty when the noise runs lack it.
void widen_by_noise(const FolderPair& f, const CellKey& key, CompareCell& c, std::optional<double>& lo,
                    std::optional<double>& hi, double estimate, bool adjusted) {
  if (!f.noise) return;
  auto it = f.noise->find({f.name, key.clip, key.codec, key.measure, adjusted});
  if (it == f.noise->end()) return;
  const double half = between_run_half_width(it->second, f.opt.confidence);
  widen_interval(lo, hi, estimate, half);
  c.noise_runs = it->second.runs;
  c.noise_factor = std::exp(half);
}

// The verdict on the probe-adjusted basis: the cell's ratio over the speed probe's of the same clip.
void judge_adjusted(FolderPair& f, const CellKey& key, const CellData& ca, const CellData& cb, const ShiftTest& t,
                    const Probe& p, CompareCell& c, std::vector<std::string>& notes) {
  const CompareOptions& opt = f.opt;
  // The quotient of the two ratios, its interval from both (independent errors). With rounds, also each
  // sample over its own round's probe median (probe and decode timed at the same moment): its estimate is
  // the ratio, and the interval the wider of the two, since the probe follows the machine only in part (a
  // slow state cost MPEG-4 1.7×, the probe 1.19×).
  AdjustedRatio adj = adjust_by(t, p.test);
  const auto ra = relative_by_round(ca.samples, ca.rounds, p.a, p.rounds_a);
  const auto rb = relative_by_round(cb.samples, cb.rounds, p.b, p.rounds_b);
  if (ra && rb && adj.ci_low && adj.ci_high) {
    ShiftTest rel = shift_test(*ra, *rb, opt.confidence);
    widen_by_rounds(rel, *ra, ca.rounds, *rb, cb.rounds, opt.confidence);
    if (rel.ci_low && rel.ci_high) {
      const double lo = std::max(rel.hl_ratio / *rel.ci_low, adj.ratio / *adj.ci_low);
      const double hi = std::max(*rel.ci_high / rel.hl_ratio, *adj.ci_high / adj.ratio);
      adj = {rel.hl_ratio, rel.hl_ratio / lo, rel.hl_ratio * hi};
    }
  }
  widen_by_noise(f, key, c, adj.ci_low, adj.ci_high, adj.ratio, true);
  c.probe_ratio = p.test.hl_ratio;
  c.adjusted_ratio = adj.ratio;
  c.adjusted_ci_low = adj.ci_low;
  c.adjusted_ci_high = adj.ci_high;
  c.verdict = verdict_of(adj.ci_low, adj.ci_high, opt.threshold);
  c.basis = "adjusted";
  // Where the machine itself changed speed, dividing by the probe is not enough: decoders respond to it by
  // different amounts (between two runs on this VM whose native folder ran in a slow state, the probe moved
  // 1.17-1.21x, MPEG-4 1.48-1.66x, bai8 1.08-1.11x, so up to 3x the probe's log shift). Then only an
  // interval beyond that is a verdict.
  const double probe_shift = std::fabs(std::log(p.test.hl_ratio));
  if (probe_shift > std::log1p(opt.threshold)) {
    const double allowed = std::log1p(opt.threshold) + kProbeSensitivity * probe_shift;
    if (c.verdict != Verdict::unknown && verdict_beyond(adj.ci_low, adj.ci_high, allowed) == Verdict::same) {
      c.verdict = Verdict::unknown;
      notes.push_back(fmt::format(
          "the machine changed speed (speed probe {:.3f} in this clip): a ratio within {:.3f}..{:.3f} cannot be told "
          "from it; rerun A and B back to back",
          p.test.hl_ratio, std::exp(-allowed), std::exp(allowed)));
    }
  }
  // The probe's division must not make the claim: where the raw ratio says otherwise, the verdict would rest
  // on how far the probe followed this decoder (here once mpeg4-fast, unchanged, came out 0.92 `faster` on
  // the adjusted basis).
  const Verdict raw = verdict_of(t, opt.threshold);
  if ((c.verdict == Verdict::faster || c.verdict == Verdict::slower) && raw != c.verdict) {
    notes.push_back(fmt::format(
        "the adjusted ratio {:.3f} says {}, the raw ratio {:.3f} [{}, {}] {}: the claim would rest on dividing by "
        "the speed probe ({:.3f}), which follows a decoder only in part",
        adj.ratio, to_string(c.verdict), t.hl_ratio, fmt_ci(t.ci_low), fmt_ci(t.ci_high),
        raw == Verdict::same ? "does not" : std::string("says ") + std::string(to_string(raw)), p.test.hl_ratio));
    c.verdict = Verdict::unknown;
  }
}

// The ratio, its interval and verdict from both cells' samples (or their medians only).
void judge_samples(FolderPair& f, const CellKey& key, const CellData& ca, const CellData& cb, CompareCell& c,
                   std::vector<std::string>& notes) {
  const CompareOptions& opt = f.opt;
  c.median_a = ca.median;
  c.median_b = cb.median;
  if (f.medians_only || ca.samples.empty() || cb.samples.empty()) {
    if (ca.median && cb.median && *ca.median > 0 && *cb.median > 0) {
      c.ratio = c.median_ratio = *cb.median / *ca.median;
      notes.push_back("medians only: no samples");
    }
    return;
  }
  try {
    ShiftTest t = shift_test(ca.samples, cb.samples, opt.confidence);
    widen_by_rounds(t, ca.samples, ca.rounds, cb.samples, cb.rounds, opt.confidence);
    c.rounds_a = t.rounds_a;
    c.rounds_b = t.rounds_b;
    c.ratio = t.hl_ratio;
    c.median_ratio = t.ratio;
    c.ci_low = t.ci_low;
    c.ci_high = t.ci_high;
    c.p_value = t.p_value;
    c.verdict = verdict_of(t, opt.threshold);
    c.basis = "raw";
    if (f.want_adjust && adjustable(key.measure)) {
      if (const auto& p = f.probe(key.clip, key.measure)) judge_adjusted(f, key, ca, cb, t, *p, c, notes);
      else f.clips_unadjusted.insert(key.clip);
    }
    const bool adjusted = c.basis == "adjusted";
    if (!adjusted) {
      widen_by_noise(f, key, c, c.ci_low, c.ci_high, t.hl_ratio, false);
      if (c.noise_factor) c.verdict = verdict_of(c.ci_low, c.ci_high, opt.threshold);
    }
    if (f.noise && !c.noise_factor) {
      // Judged without the between-run spread, which a reader given noise runs would assume.
      notes.push_back(fmt::format("not in the noise runs{}: interval from these two runs alone",
                                  adjusted ? " (probe-adjusted)" : ""));
    }
    const auto judged_low = adjusted ? c.adjusted_ci_low : c.ci_low;
    const auto judged_high = adjusted ? c.adjusted_ci_high : c.ci_high;
    if (c.verdict == Verdict::same && excludes_one_within_floor(judged_low, judged_high, opt.threshold))
      notes.push_back(fmt::format(
          "the {} interval [{:.4f}, {:.4f}] excludes 1 but reaches within the {:g} % noise floor: a shift that small is "
          "not claimed",
          adjusted ? "adjusted" : "ratio's", *judged_low, *judged_high, opt.threshold * 100));
    if (!t.ci_low)
      notes.push_back(fmt::format("{} against {} samples: too few for a {:.0f} % interval", c.n_a, c.n_b,
                                  opt.confidence * 100));
  } catch (const std::invalid_argument&) {
    notes.push_back("samples not all positive: no ratio");
  }
}

// The rules on the machine's state: the speed probe is the machine's change (state); a cell timed in other
// states gets no verdict; encode and search, which have no probe of their kind, none where the probe moved.
void judge_machine(FolderPair& f, const CellKey& key, const CellData& ca, const CellData& cb, CompareCell& c,
                   std::vector<std::string>& notes) {
  if (key.codec == kSpeedProbe) {
    c.state_a = summarize_state(ca.state);
    c.state_b = summarize_state(cb.state);
    c.verdict = Verdict::state;
    notes.push_back("the speed probe times the machine, not the code: its ratio is the machine's change between "
                    "the runs, reported as state");
    return;
  }
  judge_state(c, ca, cb, notes, f.state_unknown);
  // Encode and search have no probe of their kind (allocation- and cache-heavy, unlike the decode loops):
  // where the machine's speed moved, a ratio of theirs cannot be told from it.
  const bool call_timing = key.measure.rfind("encode_", 0) == 0 || key.measure.rfind("qcp_search", 0) == 0;
  if (call_timing && f.want_adjust && c.verdict != Verdict::unknown) {
    if (const auto& p = f.probe(key.clip, "decode_cpu_ns_per_frame");
        p && std::fabs(std::log(p->test.hl_ratio)) > std::log1p(f.opt.threshold)) {
      c.verdict = Verdict::unknown;
      notes.push_back(fmt::format("the machine changed speed (speed probe {:.3f} in this clip), and encode and QCP "
                                  "search have no probe of their own kind to divide by: no verdict",
                                  p->test.hl_ratio));
    }
  }
}

CompareCell compare_cell(FolderPair& f, const CellKey& key, CellData ca, CellData cb) {
  CompareCell c;
  c.folder = f.name;
  c.clip = key.clip;
  auto m = f.fa.motion_of.find(key.clip);
  c.motion = m != f.fa.motion_of.end() ? m->second : "";
  c.codec = key.codec;
  c.measure = key.measure;
  c.run_b = f.B;
  c.unit = ca.unit;
  c.meter = ca.meter == cb.meter ? ca.meter : ca.meter + " vs " + cb.meter;
  std::vector<std::string> notes;
  if (auto q = f.qcp_note.find({key.clip, key.codec}); q != f.qcp_note.end()) notes.push_back(q->second);
  if (ca.meter != cb.meter) notes.push_back("different meters");
  c.n_a = ca.samples.size();
  c.n_b = cb.samples.size();
  if (to_common_unit(f, key, ca, cb, c, notes)) judge_samples(f, key, ca, cb, c, notes);
  judge_machine(f, key, ca, cb, c, notes);
  c.note = join(notes, "; ");
  return c;
}

// The folder's notes after its cells: the probe's shifts, the state rule's count, and what only one run held.
void note_folder_results(const FolderPair& f, std::size_t first_cell, const std::vector<std::string>& cells_only_a,
                         const std::vector<std::string>& cells_only_b, Comparison& out) {
  if (f.want_adjust) {
    std::vector<std::string> moved;
    for (const auto& [k, p] : f.probe_tests)
      if (p && k.second == "probe_cpu_ns_per_pass")
        moved.push_back(fmt::format("{} {:.3f} [{}, {}]", k.first, p->test.hl_ratio, fmt_ci(p->test.ci_low),
                                    fmt_ci(p->test.ci_high)));
    if (!moved.empty())
      out.notes.push_back(fmt::format(
          "{}/ in {}: verdicts judge each ratio divided by the speed probe's of the same clip and meter (the "
          "machine's own change, which A B C interleaving within one run cannot see); probe CPU-time B/A: {}",
          f.name, f.B, join(moved)));
    if (!f.clips_unadjusted.empty())
      out.notes.push_back(fmt::format("{}/ in {}: no speed-probe samples on both sides for clips {} (a run made before "
                                      "the probe): their verdicts judge raw ratios",
                                      f.name, f.B, join({f.clips_unadjusted.begin(), f.clips_unadjusted.end()})));
  } else if (f.opt.adjust == ProbeAdjust::automatic && f.a.cpu != f.b.cpu) {
    out.notes.push_back(fmt::format("{}/ in {}: different CPU types, so verdicts judge raw ratios (the speed probe "
                                    "would divide away the CPUs' difference; --adjust always to divide anyway)",
                                    f.name, f.B));
  }
  if (!f.state_unknown.empty()) {
    std::vector<std::string> by;
    for (const auto& [signal, n] : f.state_unknown) by.push_back(fmt::format("{} ({} cells)", signal, n));
    out.notes.push_back(fmt::format("{}/ in {}: cells whose runs were timed in different machine states get no verdict "
                                    "(each cell's note names the signal and both values): {}",
                                    f.name, f.B, join(by)));
  }
  note_common_shift(out, first_cell, f.name, f.B, f.opt.threshold);
  if (!cells_only_a.empty())
    out.notes.push_back(fmt::format("left out, only in {}: {}/ {}", f.A, f.name, join(cells_only_a)));
  if (!cells_only_b.empty())
    out.notes.push_back(fmt::format("left out, only in {}: {}/ {}", f.B, f.name, join(cells_only_b)));
}

void compare_pair(const Run& a, const Run& b, const CompareOptions& opt, const NoiseModel* noise, Comparison& out) {
  note_runs(a, b, out);
  for (const auto& name : a.folders) {
    auto fb_it = b.folder.find(name);
    if (fb_it == b.folder.end()) continue;
    FolderPair f{a, b, a.dir.string(), b.dir.string(), name, a.folder.at(name), fb_it->second, opt, noise};
    f.medians_only = !f.fa.has_samples || !f.fb.has_samples;
    f.want_adjust = opt.adjust == ProbeAdjust::always || (opt.adjust == ProbeAdjust::automatic && a.cpu == b.cpu);
    note_folder_inputs(f, out);
    std::vector<std::string> cells_only_a, cells_only_b;
    const std::size_t first_cell = out.cells.size();
    for (const CellKey& key : f.fa.order) {
      auto cb_it = f.fb.cells.find(key);
      if (cb_it != f.fb.cells.end()) out.cells.push_back(compare_cell(f, key, f.fa.cells.at(key), cb_it->second));
      else if (b.data.count(key.clip))  // a clip B lacks altogether is named once, above
        cells_only_a.push_back(fmt::format("{} {} {}", key.clip, key.codec, key.measure));
    }
    for (const CellKey& key : f.fb.order)
      if (!f.fa.cells.count(key) && a.data.count(key.clip))
        cells_only_b.push_back(fmt::format("{} {} {}", key.clip, key.codec, key.measure));
    note_folder_results(f, first_cell, cells_only_a, cells_only_b, out);
  }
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
  if (const auto& ms = runs.front().machine_state; ms.is_object() && ms.contains("signals"))
    out.state_sources = ms["signals"];
  out.threshold = options.threshold;
  out.confidence = options.confidence;
  out.adjust = options.adjust == ProbeAdjust::always ? "always" : options.adjust == ProbeAdjust::never ? "never" : "automatic";
  for (std::size_t i = 1; i < runs.size(); ++i) {
    out.runs_b.push_back(runs[i].dir.string());
    compare_pair(runs.front(), runs[i], options, noise ? &*noise : nullptr, out);
  }
  return out;
}

}  // namespace bap::report
