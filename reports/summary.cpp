#include "reports/summary.h"

#include <fmt/format.h>

#include "reports/csv.h"

namespace bap::report {
namespace {

std::string num(double v, int p = 3) { return format_number(v, p); }

std::string value_or_why(const Measurement& m, double scale, int p) {
  if (!m.value) return "n/a";
  return num(*m.value * scale, p);
}

std::string source_short(const Measurement& m) {
  switch (m.provenance.kind) {
    case Provenance::Kind::measured: return "measured: " + m.provenance.detail.substr(0, m.provenance.detail.find(" ("));
    case Provenance::Kind::modeled: return "modeled: " + m.provenance.detail.substr(0, m.provenance.detail.find(' '));
    case Provenance::Kind::unavailable: break;
  }
  return "unavailable";
}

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

void table2(std::string& o, const std::vector<ClipStudy>& clips) {
  o += "| motion | f | b=8 feasible | b=8 FDF/nd | b=8 B | b=8 DEF cm | packed b/FDF/nd | packed B | packed DEF cm |"
       " MPEG-4 DEF cm | decode cycles/frame M4 | BAI b=8 | BAI packed | source |\n";
  o += "|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& c : clips) {
    o += fmt::format("| {} | {} | {} | {}/{} | {} | {} | {}{}/{}/{} | {} | {} | {} | {} | {} | {} | {} |\n", c.motion,
                     num(c.f, 4), c.bai8.feasible ? "yes" : "no (nearest shown)", c.bai8.fdf, c.bai8.nd, c.bai8.bytes,
                     num(c.bai8.def_cm), c.bai_packed.feasible ? "" : "nearest ", c.bai_packed.bits, c.bai_packed.fdf,
                     c.bai_packed.nd, c.bai_packed.bytes, num(c.bai_packed.def_cm), num(c.mpeg4.def_cm),
                     value_or_why(c.mpeg4_decode.cycles_per_frame, 1, 0), value_or_why(c.bai8_decode.cycles_per_frame, 1, 0),
                     value_or_why(c.bai_packed_decode.cycles_per_frame, 1, 0),
                     source_short(c.mpeg4_decode.cycles_per_frame));
  }
  o += "\nClosed-loop BAP-Indexing (b = 8, same budget):\n\n| motion | feasible | FDF/nd | bytes | DEF cm | open-loop DEF cm | decode cycles/frame |\n|---|---|---|---:|---:|---:|---:|\n";
  for (const auto& c : clips)
    o += fmt::format("| {} | {} | {}/{} | {} | {} | {} | {} |\n", c.motion, c.bai_closed.feasible ? "yes" : "no",
                     c.bai_closed.fdf, c.bai_closed.nd, c.bai_closed.bytes, num(c.bai_closed.def_cm), num(c.bai8.def_cm),
                     value_or_why(c.bai_closed_decode.cycles_per_frame, 1, 0));
}

void table3(std::string& o, const std::vector<ClipStudy>& clips) {
  o += "| motion | BAI encode ms (median/min) | QCP search ms (median/min, points) | MPEG-4 encode ms (median/min) |\n";
  o += "|---|---:|---:|---:|\n";
  for (const auto& c : clips)
    o += fmt::format("| {} | {} / {} | {} / {} ({}) | {} / {} |\n", c.motion, num(c.bai_encode.median_ms),
                     num(c.bai_encode.min_ms), num(c.qcp_search.median_ms, 1), num(c.qcp_search.min_ms, 1),
                     c.grid8.size(), num(c.mpeg4_encode.median_ms), num(c.mpeg4_encode.min_ms));
}

}  // namespace

std::string summary_markdown(const std::vector<SummaryRun>& runs, const std::vector<std::string>& meters,
                             const std::string& command, const std::string& machine_line, double elapsed_s,
                             const std::string& plots_note) {
  std::string o = "# bapbench tables\n\n";
  o += fmt::format("Produced by `{}` on {} in {:.1f} s. The CSV files beside this page hold every column with its "
                   "source; this page shows a selection.\n\n",
                   command, machine_line, elapsed_s);
  o += "## Meters\n\n";
  for (const auto& m : meters) o += "- " + m + "\n";
  if (!plots_note.empty()) o += "\n## Figures\n\n" + plots_note + "\n";
  o += "\nDEF is eq. 8 (sum over joints of the mean joint distance), shown in cm (CMU: 1 unit = 0.0254/0.45 m). "
       "WNIC energies are modeled by eq. 10; decode cycles say which meter gave them.\n";
  for (const auto& r : runs) {
    o += fmt::format("\n## {} (`{}/`)\n\n### Table 1: sizes and WNIC energy\n\n", r.title, r.folder);
    table1(o, r.clips);
    o += "\n### Table 2: equal-size comparison (budget f = MPEG-4 bytes / raw bytes)\n\n";
    table2(o, r.clips);
    o += "\n### Table 3: compression time (steady_clock)\n\n";
    table3(o, r.clips);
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
