#pragma once
// The coordinator of `bapbench duet`: starts the workers (bench/runner/duet_worker.h) as child processes,
// calibrates each cell once, then runs rounds: every cell in a new random order, and within a cell one batch
// of each worker back to back, in a random order. Whatever the machine does in that moment hits both sides
// of the round's ratio. Returns the series for reports/duet.h; writes nothing itself.
#include <cstdint>
#include <string>
#include <vector>

#include "reports/duet.h"

namespace bap::bench {

enum class DuetPin { same, swap, none };

struct DuetOptions {
  std::string program_a, program_b;           // bapbench binaries
  std::vector<std::string> args_a, args_b;    // each side's own worker options (--a-args, --b-args)
  std::vector<std::string> worker_args;       // both sides': --clips, --no-native, --codecs, --cells, ...
  bool noise = false;                         // a second worker of A (A') in the same rounds: the A/A floor
  double threshold = 0.03, confidence = 0.95;
  int max_rounds = 40;
  double max_time = 120;                      // seconds of rounds (the workers' preparation not counted)
  double batch_seconds = 0.005;               // of repetitions per batch, about
  double rep_seconds = 0.001;                 // one repetition, about
  double ready_timeout = 900, batch_timeout = 60;
  DuetPin pin = DuetPin::same;
  int pin_cpu = -1;                           // -1: the CPU the coordinator is on when it starts
  std::uint64_t seed = 0;                     // 0: from the clock (recorded in duet.json)
  std::string progress = "auto";
};

DuetPin parse_duet_pin(const std::string& text);  // UsageError

// Throws WorkerFailure (bench/runner/duet_process.h) when a worker dies, hangs or answers outside the protocol.
report::DuetInput run_duet(const DuetOptions& options);

// "--decoder avx2 --clips jog" → its words (no shell: split at whitespace).
std::vector<std::string> split_args(const std::string& text);

}  // namespace bap::bench
