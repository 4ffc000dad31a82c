#pragma once
// `bapbench duet`'s results in compare's shapes: a report::Comparison (duet.csv has compare.csv's columns),
// with `method: duet` in its JSON and the paired series, change points and noise floors beside.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/compare.h"
#include "reports/duet_stats.h"

namespace bap::report {

// One cell's batches, one per round and side, in time order.
struct DuetSeries {
  std::string key, folder, clip, motion, codec, measure, unit, meter;
  std::size_t calls = 0, reps = 0;   // per batch: calls per repetition, repetitions
  std::vector<double> a, b, aa;      // the batch medians per round (aa: the A/A worker's, with --noise)
  // Per batch, the machine as the worker saw it at the batch's end ("running_tasks", "load_1min",
  // "involuntary_switches"; NaN where unread).
  std::vector<std::map<std::string, double>> state_a, state_b;
};

struct DuetInput {
  std::string run_a, run_b;          // "A: <worker command>"
  std::vector<DuetSeries> series;
  double threshold = 0.03;           // the stated default noise floor (without --noise)
  double confidence = 0.95;
  bool noise = false;                // an A/A worker ran in the same rounds: per-cell floors from it
  std::vector<std::string> notes;
  nlohmann::json meta;               // rounds, seed, pinning, timings, workers: into duet.json's "duet"
};

struct DuetOutcome {
  Comparison comparison;
  nlohmann::json json;    // comparison.json() with method "duet" and the series
  std::string markdown;
};

DuetOutcome duet_outcome(const DuetInput& in);

// DIR/duet.csv, duet.json, duet.md, each atomically (and DIR created), only once everything is measured.
void write_duet(const DuetOutcome& o, const std::filesystem::path& dir);

}  // namespace bap::report
