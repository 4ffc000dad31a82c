#pragma once
// The machine-speed probe: a fixed workload that no codec change touches, timed in every interleaved
// decode group beside the decodes (samples.csv codec `speed-probe`). Between two runs on one machine, a
// decode's ratio over the probe's ratio removes what the machine did (a VM host's frequency, co-tenants)
// and keeps what the code did: `compare` judges on that adjusted ratio.
#include "bench/runner/runner.h"

namespace bap::bench {

// One pass: integer multiply chains (the core clock) and branchy searches of a small cumulative table
// (what an arithmetic decoder does), about 0.1 ms. "frames" = 1: its figures are per pass.
Candidate speed_probe();

}  // namespace bap::bench
