#pragma once
// `bapbench search` as a job: the QCP search of sec. 4.3 on one motion, its grid as CSV, the result as
// text or JSON (codecs/bapindex/qcp_search.h searches).
#include <string>

#include "codecs/bapindex/qcp_search.h"
#include "codecs/motion/motion.h"

namespace bap::bench {

struct SearchJob {
  bapindex::SearchOptions search;  // stop and on_progress are set by the job
  bool budget_given = false;       // --budget-bytes rather than --f
  std::string grid;                // CSV of every grid point; empty: none (checked by the caller)
  std::string progress = "auto";
  int threads = 0;                 // OpenMP threads; 0: every core
  bool json = false;
  double time_limit = 0;           // seconds; 0: none
};

// Searches `m`, prints the result and writes the grid. Returns the exit code: kExitOk, kExitFailure
// (nothing feasible) or kExitTimeLimit (cut short: the best is of the points searched).
int run_search_job(const SearchJob& job, const Motion& m);

}  // namespace bap::bench
