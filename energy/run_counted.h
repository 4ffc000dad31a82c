#pragma once
// Runs a command under a CounterGroup, like a small `perf stat`: counting starts at exec and
// includes the command's children.
#include <string>
#include <vector>

#include "energy/counters.h"
#include "energy/measurement.h"

namespace bap {

struct CountedRun {
  int exit_code = 0;          // the command's exit status (128 + signal when killed)
  bool signaled = false;
  double wall_s = 0;
  std::vector<CounterEvent> events;
  std::vector<Measurement> counts;  // one per event, measured or unavailable
  std::vector<std::string> notes;
};

// Throws UsageError (empty command, or it cannot be executed) or IoError (fork/pipe failed).
CountedRun run_counted(const std::vector<std::string>& argv, const std::vector<std::string>& events,
                       CounterOptions options = {});

}  // namespace bap
