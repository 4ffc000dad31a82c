#pragma once
// The size–error–energy frontier (`bapbench frontier`, and the reduced one `tables` runs): one row
// per codec setting per clip, the Pareto sets, the equal-error table, and their CSV/JSON/Markdown.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"
#include "reports/study.h"

namespace bap::report {

struct FrontierPoint {
  std::string clip, motion, codec;
  std::string settings;  // the swept options, "step=16" / "bits=8;closed-loop=1;fdf=0"
  std::string params;    // Codec::describe()
  double fps = 0, duration_s = 0;
  std::size_t frames = 0, bytes = 0;
  double max_error_cm = 0, def_cm = 0, p99_cm = 0, rms_cm = 0;
  // Decode cost per frame: the best meter present (perf cycles, else thread CPU ns), named; perf cycles
  // alone (unavailable without a PMU, with why); wall ns with spread.
  Measurement cost_per_frame, cycles_per_frame, instructions_per_frame, callgrind_instructions_per_frame;
  double ns_per_frame_median = 0, ns_per_frame_min = 0, ns_per_frame_max = 0;
  std::size_t decode_reps = 0;
  // Thread CPU ns per frame (task-clock, else the thread's CPU clock): the meter `tables` uses where
  // there are no cycles; median of the runner's repetitions, with the spread below.
  Measurement cpu_ns_per_frame;
  double cpu_ns_per_frame_min = 0, cpu_ns_per_frame_max = 0;
  // One pose at a time (Codec::sampler) over a fixed pseudo-random sequence of frames: CPU ns per pose,
  // median of the runner's repetitions, with their spread; and the codec's own statement of the cost.
  Measurement sample_ns_per_pose;
  double sample_ns_min = 0, sample_ns_max = 0;
  std::size_t sample_reps = 0;
  std::string sample_cost;
  double encode_ms_median = 0, encode_ms_min = 0;
  std::size_t encode_reps = 0;
  std::vector<WnicFigure> wnic;         // eq. 10 at each bandwidth, for the whole clip [mJ]
  Measurement decode_energy_per_frame;  // J: RAPL, or the CPU model from the cycles
  // J, beside RAPL's: the whole-machine meters over work/idle windows (--meters hwmon,battery), with ± bounds.
  Measurement hwmon_energy_per_frame = Measurement::unavailable("energy_per_frame", "J", "hwmon not requested (--meters)");
  Measurement battery_energy_per_frame = Measurement::unavailable("energy_per_frame", "J", "battery not requested (--meters)");
  std::optional<double> hwmon_uncertainty_per_frame, battery_uncertainty_per_frame;
  bool pareto_max = false, pareto_def = false;
  // For corpus totals (reports/corpus_totals.h): the clip as float32 values (frames × dofs × 4 bytes),
  // the joints the errors count, their mean distance; and ACL's error on virtual points 3 cm from each
  // bone (codecs/motion/virtual_points.h) over `vp_samples` (frame, bone) samples.
  std::size_t raw_bytes = 0, error_joints = 0, vp_samples = 0;
  double mean_error_cm = 0, vp_max_error_cm = 0, vp_p99_cm = 0, vp_mean_cm = 0;

  // Client energy per second of motion [mJ/s = mW]: WNIC reception at `wnic[i]` plus decode.
  std::optional<double> client_mW(std::size_t i) const;
};

// Marks pareto_max / pareto_def within each clip: no other point of the clip has fewer or equal
// bytes and lower or equal error, one of them strictly.
void mark_pareto(std::vector<FrontierPoint>& points);

// Bytes of one codec on one clip at max joint error E, log–log interpolated between the codec's own
// Pareto points that bracket E; empty with the reason outside its range (never extrapolated).
struct EqualErrorCell {
  std::string clip, codec;
  double fps = 0;  // the rate of the points it comes from (a frontier may run several)
  double error_cm = 0;
  std::optional<double> bytes;
  std::string note;  // "interpolated between step=8 and step=16", or why empty
};
inline const std::vector<double> kEqualErrorLevelsCm = {0.01, 0.1, 1, 5};
std::vector<EqualErrorCell> equal_error_table(const std::vector<FrontierPoint>& points,
                                              const std::vector<double>& levels_cm = kEqualErrorLevelsCm);

// frontier.csv, frontier.json and frontier_equal_error.csv in `dir` (atomic writes).
// FrontierWriter writes the same files a clip at a time, so that a run over a corpus keeps no clip's
// points once written: each file goes to a temporary in `dir`, and finish() fsyncs and renames them
// (the destructor removes them unless finished). Every add() must give the same bandwidths (the CSV
// header is the first add's). frontier.json: {"points": [...], "equal_max_error": [...], "meta": {...}}.
struct FrontierTexts {  // one batch's rows as text: CSV with its header line, JSON one object per row
  std::string csv, equal_error_csv;
  std::vector<std::string> point_json, cell_json;
};
FrontierTexts frontier_texts(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& table);
class FrontierWriter {
 public:
  explicit FrontierWriter(const std::filesystem::path& dir);
  ~FrontierWriter();
  FrontierWriter(const FrontierWriter&) = delete;
  FrontierWriter& operator=(const FrontierWriter&) = delete;
  void add(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& cells);
  void finish(const std::string& meta_json_text);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
void write_frontier(const std::filesystem::path& dir, const std::vector<FrontierPoint>& points,
                    const std::vector<EqualErrorCell>& table, const std::string& meta_json_text = "{}");
std::vector<std::string> frontier_csv_header();

// Draws frontier_<clip>_{size,cost,energy}.{png,svg} in `dir` from its frontier.csv with
// scripts/plot-frontier (gnuplot), run with an argv, no shell; IoError when it fails. Returns the PNGs
// drawn for `clips`, relative to `dir`.
std::vector<std::string> plot_frontier(const std::filesystem::path& dir, const std::vector<std::string>& clips,
                                       const std::string& commit);

// frontier.csv and frontier_equal_error.csv read back, for a merge's summary: the points' deterministic
// fields (clip, motion, fps, frames, codec, settings, params, bytes, errors, Pareto flags; no timings)
// and the equal-error cells (bytes as the CSV rounds them). InputError naming the file and line when a
// cell is malformed.
std::vector<FrontierPoint> read_frontier_points(const std::filesystem::path& frontier_csv);
std::vector<EqualErrorCell> read_equal_error_table(const std::filesystem::path& equal_error_csv);

// The summary.md section: the equal-error table per clip and the pictures (paths relative to summary.md).
std::string frontier_markdown(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& table,
                              const std::vector<std::string>& pictures, const std::string& heading);

}  // namespace bap::report
