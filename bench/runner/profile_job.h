#pragma once
// `bapbench profile` as a job: deterministic decode cost (callgrind instruction counts of
// bapbench_profile) against a committed baseline, with a regression gate. Real perf counters are
// reported where they work, never gated on.
#include <string>

namespace bap::bench {

struct ProfileJob {
  std::string driver, valgrind = "valgrind", baseline, out = "profile.csv", clips, codecs, work;
  int reps = 3, runs = 1;
  double tolerance_pct = 2.0;
  bool cache_sim = false, update_baseline = false, perf = true;
  std::string compiler, cxx_flags;  // the build's, for a rewritten baseline
};

// Writes job.out (and the baseline with update_baseline); returns kExitFailure on a regression above
// the tolerance, else kExitOk.
int run_profile_job(const ProfileJob& job);

}  // namespace bap::bench
