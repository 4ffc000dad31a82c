// corpus.csv and corpus.md: the writer of reports/corpus_totals.h's rows.
#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "base/atomic_file.h"
#include "reports/corpus_totals.h"
#include "reports/csv.h"

namespace bap::report {

namespace {
std::string g(double v) { return fmt::format("{:.6g}", v); }
std::string opt(const std::optional<double>& v, const char* f = "{:.6g}") {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string();
}
std::string dash(const std::optional<double>& v, const char* f) { return v ? fmt::format(fmt::runtime(f), *v) : "–"; }
}  // namespace

void write_corpus(const std::filesystem::path& dir, const std::vector<CorpusTotal>& totals, const std::string& command) {
  CsvTable t({"fps", "error_metric", "codec", "target_max_error_cm", "trials", "trials_met", "frames", "raw_float_bytes",
              "bytes", "ratio", "max_error_cm", "p99_cm_max_over_trials", "p99_cm_weighted_mean", "mean_error_cm",
              "decode_cpu_ns_per_frame", "sample_ns_per_pose", "encode_s", "relative_trials",
              "bytes_vs_" + kCorpusReferenceCodec + "_p10", "bytes_vs_" + kCorpusReferenceCodec + "_median",
              "bytes_vs_" + kCorpusReferenceCodec + "_p90"});
  for (const auto& r : totals) {
    t.cell(g(r.fps)).cell(metric_key(r.metric)).cell(r.codec).cell(g(r.target_cm));
    t.cell_int(static_cast<long long>(r.trials)).cell_int(static_cast<long long>(r.trials_met));
    if (r.complete()) {
      t.cell_int(static_cast<long long>(r.frames)).cell_int(static_cast<long long>(r.raw_bytes));
      t.cell_int(static_cast<long long>(r.bytes)).cell(g(r.ratio)).cell(g(r.max_error_cm)).cell(g(r.p99_max_cm));
      t.cell(g(r.p99_mean_cm)).cell(g(r.mean_error_cm)).cell(opt(r.decode_ns_per_frame)).cell(opt(r.sample_ns_per_pose));
      t.cell(g(r.encode_s));
    } else {
      for (int i = 0; i < 11; ++i) t.cell(std::string());
    }
    t.cell_int(static_cast<long long>(r.relative_trials));
    t.cell(opt(r.relative_p10)).cell(opt(r.relative_median)).cell(opt(r.relative_p90));
    t.end_row();
  }
  t.write(dir / "corpus.csv");
  write_file_atomic(dir / "corpus.md", corpus_markdown(totals, command));
}

bool write_corpus_totals(const std::filesystem::path& dir, const std::string& command) {
  const std::filesystem::path csv = dir / "frontier.csv";
  const auto h = read_csv_header(csv);  // the header alone: the points are streamed below
  if (std::find(h.begin(), h.end(), "raw_float_bytes") == h.end()) return false;
  write_corpus(dir, corpus_totals(read_corpus_points(csv)), command);
  return true;
}

std::string corpus_markdown(const std::vector<CorpusTotal>& totals, const std::string& command) {
  std::string s = "# Corpus totals\n\n";
  if (!command.empty()) s += fmt::format("From the frontier points of `{}` (the first part's command line).\n\n", command);
  s += fmt::format(
      "Each codec at its smallest-bytes setting whose max error is at most the target on each trial, summed over "
      "the trials; a dash where some trial has no such setting (`trials met` says on how many it has one). Raw "
      "bytes: frames × dofs × 4 (float32). Max: the largest per-trial max. p99 ≤: the largest per-trial 99th "
      "percentile, an upper bound on the pooled p99; p99 w.: per-trial p99s weighted by their samples. Mean: "
      "pooled exactly over every (frame, joint) or (frame, bone) sample. Decode: CPU ns per frame, total over "
      "total frames; sample: CPU ns per pose, mean over trials, where the codec samples a pose without a full "
      "decode; encode: seconds, one encode per trial at its chosen setting. ÷ {0}: each trial's bytes over "
      "{0}'s at the same target (both at their smallest meeting setting), p10 / median / p90 across the trials "
      "where both meet it (linear interpolation).\n\n",
      kCorpusReferenceCodec);
  std::set<std::pair<double, int>> seen;
  for (const auto& head : totals) {
    if (!seen.insert({head.fps, static_cast<int>(head.metric)}).second) continue;
    s += fmt::format("## {} fps, error on {} ({} trials)\n\n", g(head.fps), metric_name(head.metric), head.trials);
    s += "| target | codec | trials met | raw MB | compressed KB | ratio | max cm | p99 ≤ cm | p99 w. cm | mean cm | "
         "decode ns/frame | sample ns/pose | encode s | ÷ " + kCorpusReferenceCodec + " p10 / median / p90 |\n";
    s += "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const auto& r : totals) {
      if (r.fps != head.fps || r.metric != head.metric) continue;
      s += fmt::format("| {} cm | `{}` | {} / {} |", g(r.target_cm), r.codec, r.trials_met, r.trials);
      if (r.complete())
        s += fmt::format(" {:.2f} | {:.1f} | {:.2f} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {} | {} | {:.3g} |",
                         static_cast<double>(r.raw_bytes) / 1e6, static_cast<double>(r.bytes) / 1e3, r.ratio,
                         r.max_error_cm, r.p99_max_cm, r.p99_mean_cm, r.mean_error_cm, dash(r.decode_ns_per_frame, "{:.0f}"),
                         dash(r.sample_ns_per_pose, "{:.0f}"), r.encode_s);
      else
        s += " – | – | – | – | – | – | – | – | – | – |";
      if (r.relative_median)
        s += fmt::format(" {:.3f} / {:.3f} / {:.3f} ({} trials) |\n", *r.relative_p10, *r.relative_median, *r.relative_p90,
                         r.relative_trials);
      else
        s += " – |\n";
    }
    s += "\n";
  }
  return s;
}

}  // namespace bap::report
