#pragma once
// Plain results of one clip at one frame rate, as the tables need them. The runner fills these in;
// the table builders only read them (reports/ knows nothing of codecs).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/decode_traffic.h"
#include "base/table_cell.h"
#include "energy/machine_state.h"
#include "energy/measurement.h"

namespace bap::report {

struct WnicFigure {
  double bandwidth_bps = 0;
  std::string bandwidth_label;  // "128kbps"
  double energy_mJ = 0;
  bool realtime = true;         // S/B ≤ T
  std::string source;           // Provenance label: modeled:wnic:eq10 ...
};

struct StreamFigures {
  std::string codec;   // the registry's codec name
  std::string params;  // Codec::describe()
  std::size_t bytes = 0;   // the real encoded size
  double def = 0, def_cm = 0, max_error_cm = 0;  // eq. 8, length units and cm
  std::vector<WnicFigure> wnic;
};

// Per-repetition samples of one meter, normalised per frame (decode) or per call (encode, search).
// `measure`, `unit` and `meter` are samples.csv's columns of the same names.
// Per-repetition samples of one meter, each normalised per frame (or per pass, for the speed probe):
// what the runner measures and samples.csv holds.
struct SampleSeries {
  std::string measure;  // samples.csv names: decode_cpu_ns_per_frame, decode_wall_ns_per_frame, ...
  std::string unit;     // "ns", "cycles", "instructions", "ticks"
  std::string meter;    // "task-clock", "thread-cputime", "steady_clock", "tsc", "perf:cycles"
  std::vector<double> values;
  std::vector<int> rounds = {};  // per value: the decode round it was timed in; empty: one round
  std::vector<MachineState> state = {};  // per value: the machine over the interval it was timed in; empty: not read
};

// The machine-speed probe's samples.csv codec, and its measure beside a decode measure:
// decode_cpu_ns_per_frame -> probe_cpu_ns_per_pass; "" for a measure that is not decode_*_per_frame.
inline constexpr const char* kSpeedProbe = "speed-probe";
std::string speed_probe_measure(const std::string& decode_measure);

// A whole-machine meter's figure (hwmon, the battery gauge) over interleaved work/idle windows.
struct WindowEnergyFigure {
  Measurement per_frame_J = Measurement::unavailable("energy_per_frame", "J", "not measured");  // net, work − idle
  std::optional<double> uncertainty_J;  // the ± bound of per_frame_J (from the reading's step size and update period)
  std::optional<double> work_power_W, idle_power_W, spread_per_frame_J;
  std::optional<double> process_cpu_s_per_frame;  // this process's CPU time per frame over the same windows
  std::size_t pairs = 0, pairs_used = 0;
  double window_s = 0;
};

struct DecodeCost {
  std::string codec;  // the study row's label: table2.csv's prefix and samples.csv's codec
  // The headline: the best meter present (perf cycles, else CPU time in ns), named by cost_meter.
  Measurement cost_per_frame;
  std::string cost_unit, cost_meter, cost_measure;  // cost_measure: its samples' measure name
  Measurement cycles_per_frame, instructions_per_frame;  // perf only; unavailable otherwise
  double cycles_running_min = 0;                          // min running fraction over the repetitions
  Measurement cpu_ns_per_frame, ns_per_frame, tsc_per_frame;  // CPU time, wall time, TSC ticks (an extra)
  Measurement energy_per_frame_J;
  std::vector<std::string> warnings;  // RAPL interval warnings, also in energy_per_frame_J's provenance
  nlohmann::json energy_domains = nlohmann::json::array();  // RAPL per package domain (energy.json); empty without RAPL
  WindowEnergyFigure hwmon_energy, battery_energy;  // beside RAPL's: whole-machine meters (--meters hwmon,battery)
  std::vector<SampleSeries> samples;  // every meter's per-repetition samples
  std::vector<Measurement> bus;  // modeled bus energies (mJ per decode of the clip): mw, cm, mg, total
  std::optional<DecodeTraffic> traffic;  // what the counting decoder says one decode reads and writes
  std::string traffic_source;            // its Provenance label, or why there is none
  std::size_t reps = 0, calls_per_rep = 1, warmup_reps = 0;
  bool warmed = false;
  std::string stop;  // "ci", "time cap", "rep cap"
  std::size_t values_per_call = 0, frames_per_call = 0;
  const SampleSeries* series(const std::string& measure) const {
    for (const auto& s : samples)
      if (s.measure == measure) return &s;
    return nullptr;
  }
};

struct Timing {
  double median_ms = 0, min_ms = 0;
  std::size_t reps = 0;
  std::string meter = "steady_clock";
  std::vector<double> wall_ms, cpu_ms;  // per call; cpu_ms empty where the work is multi-threaded
  std::vector<int> rounds;              // per call: the round it was timed in; empty: one round
  std::vector<MachineState> state;      // per call: the machine over the call; empty: not read
  int threads = 1;  // OpenMP threads the timed work ran on
};

// One row of the study (codecs/study/study.h) on one clip: its stream's figures, what its rule chose,
// and its timings.
struct StudyStream {
  std::string label;  // column prefix (prefix()) and samples.csv codec: mpeg4, bai8, bounded-rans
  std::string title;  // summary.md's name
  bool table1 = false, table2 = false;
  bool budget = false;       // its file bytes are Table 2's budget
  bool reference = false;    // Table 2 gives the other rows' decode cost over this one's
  bool fits_budget = false;  // <label>_feasible: the rule met the budget and the real file fits
  bool feasible = false;
  int def_cm_precision = 4;
  StreamFigures stream;
  std::vector<NamedCell> settings;  // Table 2's <prefix>_<name> cells, in the rule's order
  DecodeCost decode;                // Table 2 rows: the decode cost (or why not timed)
  std::string encode_timing;        // Table 3's <name>_encode_ms, or empty
  Timing encode;
  std::string search_timing;        // Table 3's <name>_ms (all threads) and <name>_1t_ms, or empty
  Timing search, search_single;
  // "mpeg4-fast" → "mpeg4_fast": the CSV columns' prefix.
  std::string prefix() const;
};

struct ClipStudy {
  std::string motion, clip, source, asf;
  std::size_t frames = 0, dofs = 0;
  double fps = 0, source_fps = 0, duration_s = 0;
  std::size_t raw_bytes = 0;
  double metres_per_unit = 0;

  double f = 0;                   // the budget row's bytes / raw bytes
  std::size_t budget_bytes = 0;   // the budget row's file bytes, exactly: a row fits when its file does
  std::vector<StudyStream> streams;  // the budget row first, then the registry's order
  std::vector<NamedCell> table2_cells, table3_cells;  // cells the rows name alone (grid_points, ...)
  std::vector<FigureRows> figures;   // Figs. 4–6 data, in the rows' blocks
  std::vector<std::string> notes;    // the rows' sentences for summary.md
  std::optional<DecodeCost> speed_probe;  // timed in the same group as the decodes; its figures are per pass

  // The interleaved decode measurement of this clip.
  int decode_cpu = -1;           // the CPU the timed thread was pinned to; -1 when not
  std::string decode_pinning;    // "pinned to CPU 1" or why not
  double load_before = -1, load_after = -1;  // 1-minute load average around it; -1 unreadable
  std::vector<MachineState> decode_states;   // per round: the machine over its timed repetitions
  int online_cpus = 0;
  double decode_seconds = 0;
  int decode_rounds = 1;         // rounds whose samples are pooled (bench::measure_decode_rounds)

  const StudyStream* budget() const;
  const StudyStream* find(const std::string& label) const;
  StudyStream* find(const std::string& label);
  // Every Table 2 row's decode cost, in Table 2's order (the speed probe apart): what samples.csv,
  // energy.json and the RAPL warnings walk.
  std::vector<const DecodeCost*> decode_costs() const;
};

}  // namespace bap::report
