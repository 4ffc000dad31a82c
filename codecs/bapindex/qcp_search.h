#pragma once
// QCP search (sec. 4.3): every (FDF, nd, b) on a grid, its size T (eq. 2–4) and distortion DEF
// (eq. 7–8); the best point minimises M = T^γ · DEF^δ (eq. 9) subject to eq. 6, read as "the real
// file fits": T + the fixed file overhead ≤ the budget in bytes (⌊f · 4mn⌋, or a byte count given).
#include <functional>
#include <string>
#include <vector>

#include "codecs/bapindex/bapindex.h"

namespace bap::bapindex {

struct SearchOptions {
  double f = 0.35;      // eq. 6 budget fraction of the raw 4mn bytes: ⌊f · 4mn⌋ file bytes
  std::size_t budget_bytes = 0;  // > 0: the budget in file bytes instead (e.g. an MPEG-4 file's exact size)
  double gamma = 1.0;   // eq. 9
  double delta = 1.0;   // eq. 9
  std::vector<int> bits{8};
  std::vector<bool> packs{false};  // index layouts to enumerate (DEF is the same for both)
  int fdf_min = 0, fdf_max = -1;   // -1: m
  int nd_min = 30, nd_max = -1;    // -1: n − 1 (larger nd is the same single segment); always searched
  int nd_step = 1;
  // The codec settings shared by every point (fdf, bits, nd and pack of `base` are ignored).
  Params base{};
  // The FK loop of the DEF evaluation (ASF skeletons; every path gives the same DEF bit for bit).
  DecoderPath fk_path = DecoderPath::automatic;
  // The bucketing: scalar (one pass per FDF) or avx512 (eight FDFs per pass, SegmentLists::
  // build_lanes); automatic takes avx512 where the CPU has AVX-512 F/BW/DQ/VL. Same grid bit for bit.
  DecoderPath bucket_path = DecoderPath::automatic;
  // Called after each (b, nd) task with (tasks done, tasks in all), from one thread at a time.
  std::function<void(std::size_t done, std::size_t total)> on_progress = {};
  // Asked before each (b, nd) task, from any thread (--time-limit): true skips the task, whose
  // points are left out of the grid.
  std::function<bool()> stop = {};
};

struct GridPoint {
  int fdf = 0, nd = 0, bits = 8;
  bool packed = false;
  std::size_t size_bytes = 0;  // T: size_model(..., kSegmentOverheadBytes); the file adds kFileOverheadBytes
  std::size_t file_bytes = 0;  // the .bai file's bytes at this point: size_bytes + kFileOverheadBytes
  double def = 0;              // eq. 8, skeleton length units
  double max_error = 0;        // largest joint distance, length units
  double merit = 0;            // M = T^γ · DEF^δ (eq. 9)
  bool feasible = false;       // fits(file_bytes, budget): the whole file fits (eq. 6)
};

// Table 2's and the search's one feasibility rule: a point is feasible when its whole file fits.
inline bool fits(std::size_t file_bytes, std::size_t budget_bytes) { return file_bytes <= budget_bytes; }
// ⌊f · 4mn⌋, the budget in bytes of eq. 6 (throws UsageError unless f > 0 is finite).
std::size_t budget_of_fraction(double f, std::size_t n, std::size_t m);

struct SearchResult {
  std::size_t n = 0, m = 0;
  double metres_per_unit = 0;
  double f = 0, gamma = 1, delta = 1;  // f: budget_bytes / 4mn when the budget was given in bytes
  std::size_t budget_bytes = 0;  // file bytes allowed: ⌊f · 4mn⌋ or SearchOptions::budget_bytes
  std::vector<GridPoint> grid;   // ordered by bits, nd, fdf, packed
  bool feasible = false;         // some point meets eq. 6
  GridPoint best;                // the minimum of M when feasible; else the nearest point (smallest T)
  std::size_t tasks_total = 0;   // (b, nd) tasks of the grid
  std::size_t tasks_skipped = 0;  // left out because SearchOptions::stop said so: the grid is partial
};

// Throws UsageError on bad ranges (empty grid, f ≤ 0, nd_step < 1) or an impossible QCP.
SearchResult qcp_search(const Motion& motion, const SearchOptions& opt);

// Re-selects the best point of an existing grid for another budget in file bytes (DEF does not depend on it).
SearchResult select_best(SearchResult r, std::size_t budget_bytes);
// The same with the budget ⌊f · 4mn⌋.
SearchResult select_best(SearchResult r, double f);

// The DEF–T curve of Fig. 5: the best point for each budget in file bytes, from one grid.
struct CurvePoint {
  std::size_t budget_bytes = 0;
  bool feasible = false;
  GridPoint point;
};
std::vector<CurvePoint> def_t_curve(const SearchResult& grid, const std::vector<std::size_t>& budgets);


}  // namespace bap::bapindex
