#include "reports/summary.h"

#include <algorithm>
#include <tuple>
#include <fmt/format.h>

#include "reports/csv.h"
#include "reports/tables.h"
#include "reports/stats.h"

namespace bap::report {
namespace {

std::string num(double v, int p = 3) { return format_number(v, p); }

void table1(std::string& o, const std::vector<ClipStudy>& clips) {
  if (clips.empty()) return;
  std::vector<const StudyStream*> rows;
  for (const auto& s : clips.front().streams)
    if (s.table1) rows.push_back(&s);
  std::string titles;
  for (const auto* r : rows) titles += (titles.empty() ? "" : " / ") + r->title;
  o += "| motion | frames | raw B |";
  for (const auto* r : rows) o += " " + r->title + " B |";
  for (const auto* r : rows) o += " " + r->title + " DEF cm |";
  for (const auto& w : clips.front().streams.front().stream.wnic) o += fmt::format(" E {} mJ ({}) |", w.bandwidth_label, titles);
  o += "\n|---|---:|---:|";
  for (std::size_t k = 0; k < 2 * rows.size() + clips.front().streams.front().stream.wnic.size(); ++k) o += "---:|";
  o += "\n";
  for (const auto& c : clips) {
    o += fmt::format("| {} ({}) | {} | {} |", c.motion, c.clip, c.frames, c.raw_bytes);
    std::vector<const StudyStream*> here;
    for (const auto* r : rows)
      if (const StudyStream* s = c.find(r->label)) here.push_back(s);
    for (const auto* s : here) o += fmt::format(" {} |", s->stream.bytes);
    for (const auto* s : here) o += fmt::format(" {} |", num(s->stream.def_cm));
    for (std::size_t k = 0; !here.empty() && k < here.front()->stream.wnic.size(); ++k) {
      std::string cell;
      bool realtime = true;
      for (const auto* s : here)
        if (k < s->stream.wnic.size()) {
          cell += (cell.empty() ? "" : " / ") + num(s->stream.wnic[k].energy_mJ, 1);
          realtime = realtime && s->stream.wnic[k].realtime;
        }
      o += " " + cell + (realtime ? "" : " (not real time)") + " |";
    }
    o += "\n";
  }
}

// "12345 ±0.4%": the median and its 95 % half-width relative to it.
std::string cost_cell(const DecodeCost& d) {
  if (!d.cost_per_frame.value) return "n/a";
  const double v = *d.cost_per_frame.value;  // three significant digits at least: the fastest cost single-digit ns
  std::string out = num(v, v >= 100 ? 0 : v >= 10 ? 1 : 2);
  if (const SampleSeries* s = d.series(d.cost_measure)) {
    const auto rel = stats::summarize(s->values).median_ci95_relative();
    out += rel ? fmt::format(" ±{}%", num(*rel * 100, 1)) : " (n<6)";
  }
  return out;
}

std::string cost_meter_of(const std::vector<ClipStudy>& clips) {
  for (const auto& c : clips)
    for (const DecodeCost* d : c.decode_costs())
      if (d->cost_per_frame.value) return d->cost_meter + ", " + d->cost_unit;
  return "unavailable";
}

// How many times `row`'s decode cost `of` costs (same meter only).
std::string times(const DecodeCost& of, const DecodeCost& row) {
  if (!row.cost_per_frame.value || !of.cost_per_frame.value || row.cost_meter != of.cost_meter ||
      *row.cost_per_frame.value == 0)
    return "n/a";
  return num(*of.cost_per_frame.value / *row.cost_per_frame.value, 1) + "×";
}

void table2(std::string& o, const std::vector<ClipStudy>& clips) {
  const StudyStream* budget = clips.empty() ? nullptr : clips.front().budget();
  const std::string budget_title = budget ? budget->title : std::string("the budget row");
  o += fmt::format("Decode cost per frame: median of interleaved repetitions ± the 95 % half-width of the median, "
                   "by {} (the best meter present; perf cycles where the machine has them).\n\n",
                   cost_meter_of(clips));
  o += fmt::format("| motion | row | settings | fits | bytes (budget) | DEF cm | max error cm | decode cost/frame | "
                   "{} ÷ row |\n|---|---|---|---|---:|---:|---:|---:|---:|\n",
                   budget_title);
  for (const auto& c : clips) {
    const StudyStream* b = c.budget();
    for (const auto& r : c.streams) {
      if (!r.table2) continue;
      const std::string fits = !r.fits_budget ? (r.budget ? "budget" : "—") : r.feasible ? "yes" : "no (nearest)";
      o += fmt::format("| {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} |\n", c.motion, r.title, settings_text(r).empty() ? std::string("—") : settings_text(r), fits,
                       r.stream.bytes, c.budget_bytes, num(r.stream.def_cm), num(r.stream.max_error_cm, 4),
                       cost_cell(r.decode), b ? times(b->decode, r.decode) : std::string("n/a"));
    }
  }

  // What each decode reads and writes, from the codecs' counting decoders.
  std::string traffic;
  for (const auto& c : clips)
    for (const auto& r : c.streams) {
      const auto& tr = r.decode.traffic;
      if (!r.table2 || !tr) continue;
      auto per_symbol = [](std::optional<double> v, int p) { return v ? num(*v, p) : std::string("n/a"); };
      traffic += fmt::format("| {} | {} | {} | {} | {} | {} |\n", c.motion, r.title, per_symbol(tr->per_symbol(tr->alphabet_sum), 0),
                             per_symbol(tr->per_symbol(tr->search_steps), 2),
                             num(tr->per_frame(tr->bytes_read() + tr->bytes_written()), 0), cost_cell(r.decode));
    }
  if (!traffic.empty())
    o += "\nWhat each decode does, from the codecs' counting decoders (an untimed copy of each loop): per value, the "
         "model's mean alphabet width and the entries its symbol search compared; per frame, the bytes read and "
         "written (the bus model's input):\n\n| motion | row | mean alphabet K | search steps/value | B read+written/frame "
         "| decode cost/frame |\n|---|---|---:|---:|---:|---:|\n" + traffic;

  // Every RAPL interval warning, with the cells it affects.
  std::string warned;
  for (const auto& c : clips)
    for (const DecodeCost* d : c.decode_costs())
      for (const auto& w : d->warnings) warned += fmt::format("- {} {} decode energy: {}\n", c.motion, d->codec, w);
  if (!warned.empty()) o += "\n**RAPL warnings** (the energy cells named are affected; their `*_energy_source` says so too):\n\n" + warned;
}

void table3(std::string& o, const std::vector<ClipStudy>& clips) {
  if (clips.empty()) return;
  std::vector<const StudyStream*> encodes, searches;
  for (const auto& s : clips.front().streams) {
    if (!s.encode_timing.empty()) encodes.push_back(&s);
    if (!s.search_timing.empty()) searches.push_back(&s);
  }
  const int threads = searches.empty() ? 1 : searches.front()->search.threads;
  o += "| motion |";
  for (const auto* r : encodes) o += fmt::format(" {} encode ms (median/min) |", r->title);
  for (const auto* r : searches)
    o += fmt::format(" {0} {1} ms, 1 thread (median/min) | {0} {1} ms, {2} threads (median/min) |", r->title,
                     r->search_timing, threads);
  o += "\n|---|";
  for (std::size_t k = 0; k < encodes.size() + 2 * searches.size(); ++k) o += "---:|";
  o += "\n";
  for (const auto& c : clips) {
    o += "| " + c.motion + " |";
    for (const auto* like : encodes)
      if (const StudyStream* r = c.find(like->label)) o += fmt::format(" {} / {} |", num(r->encode.median_ms), num(r->encode.min_ms));
    for (const auto* like : searches)
      if (const StudyStream* r = c.find(like->label))
        o += fmt::format(" {} / {} | {} / {} |", num(r->search_single.median_ms, 1), num(r->search_single.min_ms, 1),
                         num(r->search.median_ms, 1), num(r->search.min_ms, 1));
    o += "\n";
  }
  o += "\nEncode times leave out the statistics `bapbench encode` prints (entropy, ideal code length): they are "
       "computed apart, untimed.\n";
}

void notes(std::string& o, const std::vector<ClipStudy>& clips) {
  std::string lines;
  for (const auto& c : clips)
    for (const auto& n : c.notes) lines += fmt::format("- {}: {}\n", c.motion, n);
  if (!lines.empty()) o += "\n" + lines;
}

// A warning when the machine was busy while decodes were timed: the 1-minute load average, less the
// benchmark's own thread, above 0.5 per online CPU.
std::string busy_warning(const std::vector<SummaryRun>& runs) {
  std::string lines;
  for (const auto& r : runs)
    for (const auto& c : r.clips) {
      const double load = std::max(c.load_before, c.load_after);
      // The decode rounds' steal and running processes (energy/machine_state.h), where read.
      double steal = -1, running = -1;
      for (const auto& st : c.decode_states) {
        if (st.steal_pct) steal = std::max(steal, *st.steal_pct);
        if (st.running_tasks) running = std::max(running, *st.running_tasks);
      }
      const bool by_load = load >= 0 && c.online_cpus > 0 && (load - 1.0) / c.online_cpus > 0.5;
      const bool by_steal = steal >= 5.0;
      const bool by_running = running >= 0 && c.online_cpus > 0 && running - 1.0 >= 0.5 * c.online_cpus;
      if (!by_load && !by_steal && !by_running) continue;
      lines += fmt::format("{} {} (load {} before, {} after{}{})", lines.empty() ? "" : ",", r.folder + "/" + c.motion,
                           num(c.load_before, 2), num(c.load_after, 2),
                           steal >= 0 ? fmt::format("; steal up to {} %", num(steal, 1)) : std::string(),
                           running >= 0 ? fmt::format("; up to {} running processes", num(running, 0)) : std::string());
    }
  if (lines.empty()) return "";
  return "**Warning: the machine was busy** while decodes were timed (1-minute load average, less this benchmark's own "
         "thread, above 0.5 per CPU; running processes besides it at least half the CPUs; or steal at least 5 %):" + lines + ". CPU-time meters exclude time spent descheduled, but caches and "
         "frequency are shared: treat small differences with care, or rerun on an idle machine.\n\n";
}

}  // namespace

std::string summary_markdown(const std::vector<SummaryRun>& runs, const std::vector<std::string>& meters,
                             const std::string& command, const std::string& machine_line, double elapsed_s,
                             const std::string& plots_note, const std::string& state_note) {
  std::string o = "# bapbench tables\n\n";
  o += fmt::format("Produced by `{}` on {} in {:.1f} s. The CSV files beside this page hold every column with its "
                   "source; this page shows a selection.\n\n",
                   command, machine_line, elapsed_s);
  o += state_note;
  o += busy_warning(runs);
  o += "## Meters\n\n";
  for (const auto& m : meters) o += "- " + m + "\n";
  if (!plots_note.empty()) o += "\n## Figures\n\n" + plots_note + "\n";
  int rounds = 1;
  for (const auto& r : runs)
    for (const auto& c : r.clips) rounds = std::max(rounds, c.decode_rounds);
  o += fmt::format(
      "\nDecode cost method: per clip all decoders and the machine-speed probe (`speed-probe`) are measured "
      "together, their repetitions interleaved (A B C A B C ...) on one pinned CPU, each after calibration by CPU "
      "time and a warm-up that runs until the median of its last 3 samples moves by less than 2 %; repetitions "
      "continue until the median's 95 % confidence half-width (order-statistic interval) is within the target of "
      "the median, or the per-measurement time cap. {}Every repetition's sample is in `samples.csv`, with its "
      "round; `bapbench compare` widens its intervals by the rounds' spread and, between runs on one CPU type, "
      "divides each ratio by the probe's.\n",
      rounds > 1 ? fmt::format("This runs in {} rounds over each batch of up to 8 clips (clip 1, 2, ..., then again), "
                               "each round from fresh copies of the streams, with its share of the repetitions; the "
                               "encode times of Table 3 too. ",
                               rounds)
                 : std::string());
  o += "\nDEF is eq. 8 (sum over joints of the mean joint distance), shown in cm (CMU: 1 unit = 0.0254/0.45 m). "
       "WNIC energies are modeled by eq. 10; each decode cost names the meter that gave it.\n";
  for (const auto& r : runs) {
    o += fmt::format("\n## {} (`{}/`)\n\n### Table 1: sizes and WNIC energy\n\n", r.title, r.folder);
    table1(o, r.clips);
    o += "\n### Table 2: equal-size comparison (fits: the row's real file bytes ≤ the budget row's file bytes; "
         "f = the budget row's bytes / raw bytes)\n\n";
    table2(o, r.clips);
    o += "\n### Table 3: compression time (steady_clock)\n\n";
    table3(o, r.clips);
    notes(o, r.clips);
    if (!r.pictures.empty()) {
      o += "\n### Figures\n\n";
      for (const auto& p : r.pictures) o += fmt::format("![{}]({})\n", p, p);
    }
  }
  if (runs.size() >= 2) {
    o += "\n## Frame rate: what changes\n\n";
    for (const auto& c0 : runs[0].clips)
      for (const auto& c1 : runs[1].clips) {
        if (c0.clip != c1.clip) continue;
        auto fit = [](const ClipStudy& c) {
          std::string out;
          for (const auto& r : c.streams)
            if (r.fits_budget)
              out += fmt::format("{}{} {} ({} B)", out.empty() ? "" : ", ", r.title, r.feasible ? "fits" : "does not fit",
                                 r.stream.bytes);
          return out;
        };
        o += fmt::format("- {}: at {} fps f = {} (budget {} B): {}; at {} fps f = {} (budget {} B): {}.\n", c0.motion,
                         num(c0.fps, 0), num(c0.f, 3), c0.budget_bytes, fit(c0), num(c1.fps, 0), num(c1.f, 3),
                         c1.budget_bytes, fit(c1));
      }
  }
  return o;
}

}  // namespace bap::report
