#pragma once
// Corpus totals in the form ACL publishes for CMU (nfrechette/acl docs/cmu_performance.md), from a
// frontier's points: per frame rate, codec and max-error target, each codec at its smallest-bytes
// setting that meets the target on each trial, summed over the trials; and each trial's bytes over
// mpeg4-fast's at the same target, as a distribution across trials. The same again with the error
// measured on virtual points 3 cm from each bone (ACL's metric) in place of the joint positions.
// Computed here; written by corpus_format.cpp.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bap::report {

// One frontier point, the columns the totals read (frontier.csv by name).
struct CorpusPoint {
  std::string clip, codec, settings;
  double fps = 0;
  std::size_t frames = 0, bytes = 0, raw_bytes = 0, error_joints = 0, vp_samples = 0;
  double max_error_cm = 0, p99_cm = 0, mean_error_cm = 0;
  double vp_max_error_cm = 0, vp_p99_cm = 0, vp_mean_cm = 0;
  std::optional<double> decode_ns_per_frame, sample_ns_per_pose;  // CPU ns; empty: not measured / no sampler
  double encode_ms = 0;
};
// InputError naming the file and line for a missing column or a cell that is not a number.
std::vector<CorpusPoint> read_corpus_points(const std::filesystem::path& frontier_csv);

enum class ErrorMetric { joints, virtual_points };
const char* metric_name(ErrorMetric m);  // "joint positions", "virtual points 3 cm"
const char* metric_key(ErrorMetric m);   // "joints", "vp3cm" (corpus.csv's error_metric)

inline const std::vector<double> kCorpusTargetsCm = {0.01, 0.05, 0.1, 0.5, 1};
inline const std::string kCorpusReferenceCodec = "mpeg4-fast";

struct CorpusTotal {
  double fps = 0;
  ErrorMetric metric = ErrorMetric::joints;
  std::string codec;
  double target_cm = 0;
  std::size_t trials = 0, trials_met = 0;  // met: some setting's max error ≤ target on that trial
  // The sums below exist when every trial is met (a total over part of a corpus is no total).
  bool complete() const { return trials > 0 && trials_met == trials; }
  std::size_t raw_bytes = 0, bytes = 0, frames = 0;
  double ratio = 0;          // raw_bytes / bytes
  double max_error_cm = 0;   // the largest per-trial max error
  double p99_max_cm = 0;     // the largest per-trial p99: an upper bound on the pooled p99
  double p99_mean_cm = 0;    // per-trial p99s, weighted by each trial's samples
  double mean_error_cm = 0;  // pooled exactly: Σ mean_i·samples_i / Σ samples_i
  std::optional<double> decode_ns_per_frame;  // Σ ns_i·frames_i / Σ frames_i; empty if a trial has none
  std::optional<double> sample_ns_per_pose;   // mean over trials; empty where the codec does not sample
  double encode_s = 0;                        // Σ of one encode at each trial's chosen setting
  // Per trial where both this codec and mpeg4-fast meet the target: bytes ÷ mpeg4-fast's bytes.
  std::size_t relative_trials = 0;
  std::optional<double> relative_p10, relative_median, relative_p90;
};

// Percentile q ∈ [0, 1] by linear interpolation between order statistics (numpy's default);
// empty for no values.
std::optional<double> percentile_linear(std::vector<double> v, double q);

// Rows in order: rate (first seen), metric (joints, then virtual points), target, codec (first seen).
std::vector<CorpusTotal> corpus_totals(const std::vector<CorpusPoint>& points,
                                       const std::vector<double>& targets_cm = kCorpusTargetsCm,
                                       const std::string& reference = kCorpusReferenceCodec);

// corpus.csv and corpus.md in `dir` (atomic writes); `command` is quoted in corpus.md.
void write_corpus(const std::filesystem::path& dir, const std::vector<CorpusTotal>& totals, const std::string& command);
// From `dir`/frontier.csv: corpus.csv and corpus.md beside it. A frontier.csv without the totals'
// columns (written before they existed) gets none, and false is returned.
bool write_corpus_totals(const std::filesystem::path& dir, const std::string& command);
std::string corpus_markdown(const std::vector<CorpusTotal>& totals, const std::string& command);

}  // namespace bap::report
