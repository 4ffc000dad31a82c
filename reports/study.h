#pragma once
// Plain results of one clip at one frame rate, as the tables need them. The runner fills these in;
// the table builders only read them (reports/ knows nothing of codecs).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/decode_traffic.h"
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
  std::string codec;   // "mpeg4", "bapindex"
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
  std::string codec;  // the stream label of table2.csv and samples.csv: mpeg4, mpeg4-fast, bai8, ...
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

struct QcpChoice {
  bool searched = false;
  bool feasible = false;   // the chosen file's real bytes fit the budget (MPEG-4's file bytes)
  int fdf = 0, nd = 0, bits = 8;
  bool packed = false;
  std::size_t bytes = 0;   // the real file size at this point
  double def = 0, def_cm = 0, max_error_cm = 0;
  std::size_t grid_points = 0;
};

struct GridCell {
  int fdf = 0, nd = 0, bits = 8;
  bool packed = false;
  std::size_t size_bytes = 0;  // T of eq. 2–4 (with the format's c1), the model the search minimises
  std::size_t file_bytes = 0;  // the real file size at this point
  double def = 0, max_error = 0;
  bool feasible = false;       // file_bytes ≤ the budget (MPEG-4's file bytes)
};

struct CurveCell {
  double f = 0;
  std::size_t budget_bytes = 0;  // file bytes allowed: ⌊f·4mn⌋, or MPEG-4's exact bytes on its own point
  bool mpeg4_point = false;      // the point at MPEG-4's size
  bool feasible = false;         // file_bytes ≤ budget_bytes
  int fdf = 0, nd = 0;
  std::size_t file_bytes = 0;
  double def = 0;
};

// Table 2's error-bounded rows (bounded-rans, bounded-pack): the codec's --max-error bisected so that
// its file is the largest that fits the budget (MPEG-4's file bytes), then encoded, decoded and
// measured like the others.
struct BoundChoice {
  bool feasible = false;  // a bound in the codec's range gives a file ≤ the budget
  double bound_cm = 0;    // the --max-error chosen (the loosest tried when infeasible)
  double tighter_cm = 0;  // the bisection's tighter end, whose file does not fit (0: none)
  std::size_t tighter_bytes = 0;
  int encodes = 0;        // encodes the bisection took
  StreamFigures stream;   // bytes, DEF and max error (the study's FK) of that file
};

struct ClipStudy {
  std::string motion, clip, source, asf;
  std::size_t frames = 0, dofs = 0;
  double fps = 0, source_fps = 0, duration_s = 0;
  std::size_t raw_bytes = 0;
  double metres_per_unit = 0;

  StreamFigures mpeg4, bai_fdf0, bai_fdf6;  // Table 1 (b = 8, nd = n − 1)

  double f = 0;                   // MPEG-4 bytes / raw bytes
  std::size_t budget_bytes = 0;   // MPEG-4's file bytes, exactly: a BAI point is feasible when its file fits
  QcpChoice bai8, bai_packed, bai_closed;  // Table 2: b = 8; packed b ∈ {4..8}; b = 8 closed-loop
  StreamFigures bai8_stream, bai_packed_stream, bai_closed_stream;
  StreamFigures mpeg4_fast;  // the same residuals, range-coded (Table 2's modern decoder column)
  DecodeCost mpeg4_decode, mpeg4_fast_decode, bai8_decode, bai_packed_decode, bai_closed_decode;
  BoundChoice bounded;        // bounded-rans at the equal-size budget
  DecodeCost bounded_decode;  // timed in the same interleaved group
  BoundChoice bounded_pack;        // bounded-pack at the equal-size budget
  DecodeCost bounded_pack_decode;  // timed in the same interleaved group
  std::optional<DecodeCost> speed_probe;  // timed in the same group; its figures are per pass
  // Every codec's decode cost above, in Table 2's order (the speed probe apart): what samples.csv,
  // energy.json and the RAPL warnings walk, so that a new stream is listed once.
  std::vector<const DecodeCost*> decode_costs() const {
    return {&mpeg4_decode, &mpeg4_fast_decode, &bai8_decode, &bai_packed_decode, &bai_closed_decode, &bounded_decode,
            &bounded_pack_decode};
  }
  // The interleaved decode measurement of this clip.
  int decode_cpu = -1;           // the CPU the timed thread was pinned to; -1 when not
  std::string decode_pinning;    // "pinned to CPU 1" or why not
  double load_before = -1, load_after = -1;  // 1-minute load average around it; -1 unreadable
  std::vector<MachineState> decode_states;   // per round: the machine over its timed repetitions
  int online_cpus = 0;
  double decode_seconds = 0;
  int decode_rounds = 1;         // rounds whose samples are pooled (bench::measure_decode_rounds)

  Timing bai_encode, qcp_search, mpeg4_encode;  // Table 3; qcp_search on all threads
  Timing qcp_search_single;                     // the same search on one thread

  int nd_step = 1;
  std::vector<GridCell> grid8;     // Fig. 4 (DEF) and Fig. 6 (T) over FDF × nd, b = 8
  std::vector<GridCell> grid8_level;  // the same grid with fdf-order=level (columns sorted by level)
  std::vector<CurveCell> curve;    // Fig. 5: DEF against T, sweeping f
  std::vector<CurveCell> curve_closed;  // the same for closed-loop BAP-Indexing (empty: --no-closed-loop)
};

}  // namespace bap::report
