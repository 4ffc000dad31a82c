#include "reports/summary.h"

#include <algorithm>
#include <tuple>
#include <fmt/format.h>

#include "reports/csv.h"
#include "reports/stats.h"

namespace bap::report {
namespace {

std::string num(double v, int p = 3) { return format_number(v, p); }

void table1(std::string& o, const std::vector<ClipStudy>& clips) {
  o += "| motion | frames | raw B | MPEG-4 B | BAI FDF=0 B | BAI FDF=6 B | MPEG-4 DEF cm | BAI0 DEF cm | BAI6 DEF cm |"
       " E 128k M4/BAI0 mJ | E 1M M4/BAI0 mJ | E 4M M4/BAI0 mJ |\n";
  o += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& c : clips) {
    o += fmt::format("| {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} |", c.motion, c.clip, c.frames, c.raw_bytes,
                     c.mpeg4.bytes, c.bai_fdf0.bytes, c.bai_fdf6.bytes, num(c.mpeg4.def_cm), num(c.bai_fdf0.def_cm),
                     num(c.bai_fdf6.def_cm));
    for (std::size_t k = 0; k < c.mpeg4.wnic.size() && k < c.bai_fdf0.wnic.size(); ++k)
      o += fmt::format(" {} / {}{} |", num(c.mpeg4.wnic[k].energy_mJ, 1), num(c.bai_fdf0.wnic[k].energy_mJ, 1),
                       c.mpeg4.wnic[k].realtime && c.bai_fdf0.wnic[k].realtime ? "" : " (not real time)");
    o += "\n";
  }
}

// "12345 ±0.4%": the median and its 95 % half-width relative to it.
std::string cost_cell(const DecodeCost& d) {
  if (!d.cost_per_frame.value) return "n/a";
  const double v = *d.cost_per_frame.value;  // three significant digits at least: BAI costs are single-digit ns
  std::string out = num(v, v >= 100 ? 0 : v >= 10 ? 1 : 2);
  if (const SampleSeries* s = d.series(d.cost_measure)) {
    const auto rel = stats::summarize(s->values).median_ci95_relative();
    out += rel ? fmt::format(" ±{}%", num(*rel * 100, 1)) : " (n<6)";
  }
  return out;
}

std::string cost_meter_of(const std::vector<ClipStudy>& clips) {
  for (const auto& c : clips)
    if (c.mpeg4_decode.cost_per_frame.value) return c.mpeg4_decode.cost_meter + ", " + c.mpeg4_decode.cost_unit;
  return "unavailable";
}

void table2(std::string& o, const std::vector<ClipStudy>& clips) {
  const std::string meter = cost_meter_of(clips);
  o += fmt::format("Decode cost per frame: median of interleaved repetitions ± the 95 % half-width of the median, "
                   "by {} (the best meter present; perf cycles where the machine has them).\n\n",
                   meter);
  o += "| motion | f | b=8 feasible | b=8 FDF/nd | b=8 B | b=8 DEF cm | packed b/FDF/nd | packed B | packed DEF cm |"
       " MPEG-4 DEF cm | decode M4 (FBA) | M4-fast (range) | BAI b=8 | BAI packed | M4 ÷ BAI | M4-fast ÷ BAI |\n";
  o += "|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  // How many times BAP-Indexing's cost the MPEG-4 decoder costs (same meter only).
  auto ratio = [](const DecodeCost& bai, const DecodeCost& m4) {
    if (!bai.cost_per_frame.value || !m4.cost_per_frame.value || bai.cost_meter != m4.cost_meter ||
        *bai.cost_per_frame.value == 0)
      return std::string("n/a");
    return num(*m4.cost_per_frame.value / *bai.cost_per_frame.value, 1) + "×";
  };
  for (const auto& c : clips) {
    o += fmt::format("| {} | {} | {} | {}/{} | {} | {} | {}{}/{}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                     c.motion, num(c.f, 4), c.bai8.feasible ? "yes" : "no (nearest shown)", c.bai8.fdf, c.bai8.nd,
                     c.bai8.bytes, num(c.bai8.def_cm), c.bai_packed.feasible ? "" : "nearest ", c.bai_packed.bits,
                     c.bai_packed.fdf, c.bai_packed.nd, c.bai_packed.bytes, num(c.bai_packed.def_cm), num(c.mpeg4.def_cm),
                     cost_cell(c.mpeg4_decode), cost_cell(c.mpeg4_fast_decode), cost_cell(c.bai8_decode),
                     cost_cell(c.bai_packed_decode), ratio(c.bai8_decode, c.mpeg4_decode),
                     ratio(c.bai8_decode, c.mpeg4_fast_decode));
  }
  o += "\nClosed-loop BAP-Indexing (b = 8, same budget):\n\n| motion | feasible | FDF/nd | bytes | DEF cm | open-loop DEF cm | decode cost/frame |\n|---|---|---|---:|---:|---:|---:|\n";
  for (const auto& c : clips)
    o += fmt::format("| {} | {} | {}/{} | {} | {} | {} | {} |\n", c.motion, c.bai_closed.feasible ? "yes" : "no",
                     c.bai_closed.fdf, c.bai_closed.nd, c.bai_closed.bytes, num(c.bai_closed.def_cm), num(c.bai8.def_cm),
                     cost_cell(c.bai_closed_decode));

  // bounded-rans and bounded-pack at the same budget: each one's bound bisected to MPEG-4's file bytes.
  o += "\nThe error-bounded codecs (bounded-rans, bounded-pack) at the same budget: each one's `--max-error` is "
       "chosen by bisection over the bound so that its file is the largest that fits MPEG-4's file bytes: the chosen "
       "bound fits, the bisection's tighter end (within 0.1 %) does not. File bytes are not monotone in the bound at "
       "the 1 % scale, so this is that crossing, not a global optimum (`bounded_rans_*` and `bounded_pack_*` in "
       "`table2.csv`; max error and DEF by the study's own FK):\n\n"
       "| motion | codec | fits | --max-error cm | bytes (MPEG-4 B) | tighter end cm: B | max error cm | DEF cm "
       "| MPEG-4 max error cm | decode cost/frame | M4 ÷ codec | M4-fast ÷ codec | codec ÷ BAI b=8 |\n"
       "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& c : clips)
    for (const auto& [name, b, d] : {std::tuple{"bounded-rans", &c.bounded, &c.bounded_decode},
                                     std::tuple{"bounded-pack", &c.bounded_pack, &c.bounded_pack_decode}}) {
      std::string over_bai = "n/a";
      if (b->stream.bytes && d->cost_per_frame.value && c.bai8_decode.cost_per_frame.value &&
          d->cost_meter == c.bai8_decode.cost_meter && *c.bai8_decode.cost_per_frame.value > 0)
        over_bai = num(*d->cost_per_frame.value / *c.bai8_decode.cost_per_frame.value, 1) + "×";
      const std::string tighter =
          b->tighter_cm > 0 ? fmt::format("{}: {}", num(b->tighter_cm, 6), b->tighter_bytes) : "none";
      o += fmt::format("| {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} |\n", c.motion, name,
                       b->feasible ? "yes" : "no (loosest bound shown)", num(b->bound_cm, 6), b->stream.bytes,
                       c.budget_bytes, tighter, num(b->stream.max_error_cm, 4), num(b->stream.def_cm),
                       num(c.mpeg4.max_error_cm, 4), cost_cell(*d), ratio(*d, c.mpeg4_decode),
                       ratio(*d, c.mpeg4_fast_decode), over_bai);
    }

  // Where MPEG-4's decode cost comes from: the linear search over each column's alphabet.
  o += "\nWhere MPEG-4's decode cost comes from. The FBA decoder finds each symbol by a linear search down its "
       "column's cumulative-frequency table, and updates every entry above it, so its work per value grows with the "
       "alphabet width the symbols reach; `mpeg4-fast` codes the same residuals with a range coder and an O(log K) "
       "Fenwick-tree search. A column's symbol is its residual minus the column's smallest residual, so a residual "
       "near 0 sits about |min| entries down a table of K entries: the steps per value follow the alphabet width, not "
       "the entropy. Counts from the counting decoders (per value: model entries compared by the search; per frame: "
       "bytes read and written):\n\n";
  o += "| motion | M4 mean alphabet K | M4 steps/value | M4-fast steps/value | M4 B read+written/frame | M4-fast B/frame | "
       "BAI b=8 B/frame | M4 cost | M4-fast cost |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto steps = [](const DecodeCost& d) {
    const auto s = d.traffic ? d.traffic->per_symbol(d.traffic->search_steps) : std::nullopt;
    return s ? num(*s, 2) : std::string("n/a");
  };
  auto mean_alphabet = [](const DecodeCost& d) {  // of the models the coded symbols used, escape included
    const auto k = d.traffic ? d.traffic->per_symbol(d.traffic->alphabet_sum) : std::nullopt;
    return k ? num(*k, 0) : std::string("n/a");
  };
  auto bytes = [](const DecodeCost& d) {
    return d.traffic ? num(d.traffic->per_frame(d.traffic->bytes_read() + d.traffic->bytes_written()), 0)
                     : std::string("n/a");
  };
  for (const auto& c : clips)
    o += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", c.motion,
                     mean_alphabet(c.mpeg4_decode),
                     steps(c.mpeg4_decode),
                     steps(c.mpeg4_fast_decode), bytes(c.mpeg4_decode), bytes(c.mpeg4_fast_decode), bytes(c.bai8_decode),
                     cost_cell(c.mpeg4_decode), cost_cell(c.mpeg4_fast_decode));

  // Every RAPL interval warning, with the cells it affects.
  std::string warned;
  for (const auto& c : clips)
    for (const DecodeCost* d : c.decode_costs())
      for (const auto& w : d->warnings) warned += fmt::format("- {} {} decode energy: {}\n", c.motion, d->codec, w);
  if (!warned.empty()) o += "\n**RAPL warnings** (the energy cells named are affected; their `*_energy_source` says so too):\n\n" + warned;
}

void table3(std::string& o, const std::vector<ClipStudy>& clips) {
  const int threads = clips.empty() ? 1 : clips.front().qcp_search.threads;
  o += fmt::format("| motion | BAI encode ms (median/min) | QCP search ms, 1 thread (median/min) | QCP search ms, {} "
                   "threads (median/min, points) | MPEG-4 encode ms (median/min) |\n",
                   threads);
  o += "|---|---:|---:|---:|---:|\n";
  for (const auto& c : clips)
    o += fmt::format("| {} | {} / {} | {} / {} | {} / {} ({}) | {} / {} |\n", c.motion, num(c.bai_encode.median_ms),
                     num(c.bai_encode.min_ms), num(c.qcp_search_single.median_ms, 1),
                     num(c.qcp_search_single.min_ms, 1), num(c.qcp_search.median_ms, 1), num(c.qcp_search.min_ms, 1),
                     c.grid8.size(), num(c.mpeg4_encode.median_ms), num(c.mpeg4_encode.min_ms));
  o += "\nThe MPEG-4 encode time leaves out the entropy statistics `bapbench encode` prints (order-0 entropy, ideal "
       "code length): they are computed apart, untimed.\n";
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

// Issue 12 item 5: Fig. 4 in both FDF orders, compared at equal FDF and nd (equal size but for the
// level order's 2m-byte column order).
void fdf_order_sentence(std::string& o, const std::vector<ClipStudy>& clips) {
  std::string parts;
  for (const auto& c : clips) {
    if (c.grid8_level.size() != c.grid8.size() || c.grid8.empty()) continue;
    std::size_t lower = 0, compared = 0;
    double sum_file = 0, sum_level = 0;
    for (std::size_t k = 0; k < c.grid8.size(); ++k) {
      const GridCell &f = c.grid8[k], &l = c.grid8_level[k];
      if (f.fdf != l.fdf || f.nd != l.nd || f.fdf == 0) continue;  // FDF 0 is the same stream in both orders
      ++compared;
      lower += l.def < f.def;
      sum_file += f.def, sum_level += l.def;
    }
    if (compared == 0) continue;
    parts += fmt::format("{}{}: level order lower at {} of {} points, mean DEF {} cm (file) vs {} cm (level)",
                         parts.empty() ? "" : "; ", c.motion, lower, compared,
                         num(sum_file / double(compared) * c.metres_per_unit * 100, 2),
                         num(sum_level / double(compared) * c.metres_per_unit * 100, 2));
  }
  if (parts.empty()) return;
  o += "\nFDF order (Fig. 4, `fig4_<motion>.csv` file order, `fig4_<motion>_level.csv` level order), at equal FDF "
       "and nd, where the level order costs 2m bytes more for its stored column order: " + parts + ".\n";
}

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
    o += "\n### Table 2: equal-size comparison (feasible: the BAP-Indexing file's real bytes ≤ MPEG-4's file bytes; "
         "f = MPEG-4 bytes / raw bytes)\n\n";
    table2(o, r.clips);
    o += "\n### Table 3: compression time (steady_clock)\n\n";
    table3(o, r.clips);
    fdf_order_sentence(o, r.clips);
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
        o += fmt::format(
            "- {}: at {} fps MPEG-4 takes f = {} of raw and b = 8 BAP-Indexing is {} (best {} B against {} B); at {} fps "
            "f = {} and b = 8 is {} ({} B against {} B); bit-packed b = {} gives {} B.\n",
            c0.motion, num(c0.fps, 0), num(c0.f, 3), c0.bai8.feasible ? "feasible" : "infeasible", c0.bai8.bytes,
            c0.budget_bytes, num(c1.fps, 0), num(c1.f, 3), c1.bai8.feasible ? "feasible" : "infeasible", c1.bai8.bytes,
            c1.budget_bytes, c1.bai_packed.bits, c1.bai_packed.bytes);
      }
    o += "\nAt the native 120 fps, successive frames differ little, so MPEG-4's closed-loop residuals are mostly small "
         "integers and its adaptive coder gets far below one byte per value, while b = 8 BAP-Indexing never goes below "
         "one byte per indexed value (eq. 3). Dropping to 33 fps, as the paper did, makes the differences larger and "
         "MPEG-4's files relatively bigger, which is where the paper's equal-size comparison is possible. Where b = 8 "
         "has no point under the budget, the table gives the nearest (smallest) point and the bit-packed search.\n";
  }
  return o;
}

}  // namespace bap::report
