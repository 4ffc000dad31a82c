#pragma once
// The study as data (as lzbench's comp_desc[] rows): the streams of Tables 1–3 and the figures, each
// row declared on its codec's registry entry (codecs/<codec>/entry.cpp). bench/runner/study walks
// the rows of every entry; reports/ prints what they give. Nothing outside codecs/ names a codec.
#include <any>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "base/table_cell.h"
#include "codecs/common/option_spec.h"
#include "codecs/motion/motion.h"

namespace bap {

// The study's knobs (`tables --nd-min ...`), handed to every row's rule.
struct StudyParams {
  int nd_min = 30;
  int nd_step = 0;        // 0: auto, so that at most max_nd_values values of nd are searched
  int max_nd_values = 24;
  std::vector<int> packed_bits{4, 5, 6, 7, 8};
  bool closed_loop = true;       // false: rows marked `closed_loop` are left out (`--no-closed-loop`)
  bool euler_continuity = true;  // closed-loop rows code euler_continuous(motion) (codecs/motion/euler.h)
  std::vector<double> curve_f;   // Fig. 5's budget fractions; empty: 0.02..0.60
};

// What a rule knows: the clip, the knobs, and (for Table 2 rows) the budget row's figures.
struct StudyContext {
  const Motion& motion;  // at the study's rate
  const StudyParams& params;
  std::string budget_label = {};  // the budget row's label
  std::size_t budget_bytes = 0;   // its file bytes: what a Table 2 row must fit
  double budget_def = 0, budget_def_cm = 0, budget_max_error_cm = 0;  // its DEF (eq. 8) and max joint error
  double budget_fraction = 0;     // f = budget_bytes / raw bytes (4mn)
  // The file bytes of this row's codec on `motion` with `options` (an encode): for rules that bisect.
  std::function<std::size_t(const Motion& motion, const CodecOptions& options)> file_bytes = {};
};

// What a row's rule chose.
struct StudyChoice {
  CodecOptions options;  // the row's stream is encoded with these
  bool feasible = true;  // the rule met the budget (Table 2 then also checks the real file's bytes)
  std::vector<NamedCell> settings = {};  // Table 2's <label>_<name> cells (fdf, nd, ...; max_error_bound_cm, ...)
  std::vector<NamedCell> clip_cells = {};    // Table 2's cells named alone (grid_points, nd_step)
  std::vector<NamedCell> table3_cells = {};  // Table 3's deterministic cells (qcp_search_grid_points)
  std::function<Motion(const Motion&)> input = {};  // what is encoded, when not the clip itself
  std::vector<FigureRows> figures = {};  // Figs. 4–6 data
  std::vector<std::string> notes = {};   // sentences summary.md gives under the tables, per clip
};

struct StudyRow {
  std::string label;  // column prefix (- → _) and samples.csv codec: "bai8"
  std::string title;  // summary.md's name for it: "BAI b=8"
  bool table1 = false;  // a Table 1 stream (sizes and WNIC energy)
  bool table2 = true;   // a Table 2 stream: encoded under the budget rule, decode timed
  bool budget = false;  // its file bytes are Table 2's budget; one row of the study, computed first
  bool reference = false;  // Table 2 gives every later row's decode cost over this row's
  bool fits_budget = false;  // the rule fits the budget: <label>_feasible
  bool closed_loop = false;  // left out with --no-closed-loop
  int def_cm_precision = 4;  // digits of Table 2's <label>_def_cm
  // Table 3: this row's encoder is timed as <encode_timing>_encode_ms (empty: not timed).
  std::string encode_timing;
  // A search, timed for Table 3 as <search_timing>_ms on all threads and on one (empty: none), whose
  // result `choose` reads. Without one, `choose` gets an empty std::any.
  std::string search_timing;
  std::function<std::any(const StudyContext&)> search = {};
  std::function<StudyChoice(const StudyContext&, const std::any& searched)> choose;
};

// A row's rule that takes these options whatever the clip.
inline std::function<StudyChoice(const StudyContext&, const std::any&)> fixed_options(CodecOptions options) {
  return [options](const StudyContext&, const std::any&) { return StudyChoice{options}; };
}

}  // namespace bap
