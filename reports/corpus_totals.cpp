#include "reports/corpus_totals.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "base/error.h"
#include "reports/csv.h"

namespace bap::report {
namespace fs = std::filesystem;


std::vector<CorpusPoint> read_corpus_points(const fs::path& frontier_csv) {
  std::vector<CorpusPoint> out;  // streamed: only these small records are held, not the table
  for_each_csv_batch(frontier_csv, 4096, [&](const CsvTable& t, std::size_t first) {
    CsvRow c{t, frontier_csv, 0, first};
    for (c.row = 0; c.row < t.rows().size(); ++c.row) {
      CorpusPoint p;
      p.clip = c.text("clip");
      p.codec = c.text("codec");
      p.settings = c.text("settings");
      p.fps = c.number("fps");
      p.frames = c.count("frames");
      p.bytes = c.count("bytes");
      p.raw_bytes = c.count("raw_float_bytes");
      p.error_joints = c.count("error_joints_n");
      p.vp_samples = c.count("vp_samples_n");
      p.max_error_cm = c.number("max_error_cm");
      p.p99_cm = c.number("p99_cm");
      p.mean_error_cm = c.number("mean_error_cm");
      p.vp_max_error_cm = c.number("vp_max_error_cm");
      p.vp_p99_cm = c.number("vp_p99_cm");
      p.vp_mean_cm = c.number("vp_mean_cm");
      p.decode_ns_per_frame = c.maybe("decode_cpu_ns_per_frame");
      // A codec that decodes the whole stream for each pose (Codec::sample_cost "O(n): ...") has no pose
      // sampling to speak of: its per-pose figure is a full decode, left out of the totals.
      if (c.text("sample_cost").rfind("O(n)", 0) != 0) p.sample_ns_per_pose = c.maybe("sample_ns_per_pose");
      p.encode_ms = c.number("encode_ms");
      out.push_back(std::move(p));
    }
  });
  return out;
}

const char* metric_name(ErrorMetric m) {
  return m == ErrorMetric::joints ? "joint positions" : "virtual points 3 cm from each bone";
}
const char* metric_key(ErrorMetric m) { return m == ErrorMetric::joints ? "joints" : "vp3cm"; }

std::optional<double> percentile_linear(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

namespace {

double max_error(const CorpusPoint& p, ErrorMetric m) {
  return m == ErrorMetric::joints ? p.max_error_cm : p.vp_max_error_cm;
}

// The smallest-bytes point of `pts` whose max error is at most `target` (ties: the smaller error,
// then the settings text); null when none meets it.
const CorpusPoint* smallest_meeting(const std::vector<const CorpusPoint*>& pts, double target, ErrorMetric m) {
  const CorpusPoint* best = nullptr;
  for (const CorpusPoint* p : pts) {
    if (!(max_error(*p, m) <= target)) continue;
    if (!best || std::make_tuple(p->bytes, max_error(*p, m), p->settings) < std::make_tuple(best->bytes, max_error(*best, m), best->settings))
      best = p;
  }
  return best;
}

}  // namespace

std::vector<CorpusTotal> corpus_totals(const std::vector<CorpusPoint>& points, const std::vector<double>& targets_cm,
                                       const std::string& reference) {
  std::vector<double> rates;
  std::vector<std::string> codecs;
  std::map<double, std::vector<std::string>> trials;  // per rate, first seen
  using Key = std::tuple<double, std::string, std::string>;  // fps, codec, clip
  std::map<Key, std::vector<const CorpusPoint*>> by;
  for (const auto& p : points) {
    if (std::find(rates.begin(), rates.end(), p.fps) == rates.end()) rates.push_back(p.fps);
    if (std::find(codecs.begin(), codecs.end(), p.codec) == codecs.end()) codecs.push_back(p.codec);
    auto& tr = trials[p.fps];
    if (std::find(tr.begin(), tr.end(), p.clip) == tr.end()) tr.push_back(p.clip);
    by[{p.fps, p.codec, p.clip}].push_back(&p);
  }
  auto pick = [&](double fps, const std::string& codec, const std::string& clip, double target, ErrorMetric m) -> const CorpusPoint* {
    const auto it = by.find({fps, codec, clip});
    return it == by.end() ? nullptr : smallest_meeting(it->second, target, m);
  };
  std::vector<CorpusTotal> out;
  for (double fps : rates)
    for (ErrorMetric m : {ErrorMetric::joints, ErrorMetric::virtual_points})
      for (double target : targets_cm)
        for (const std::string& codec : codecs) {
          CorpusTotal t;
          t.fps = fps;
          t.metric = m;
          t.codec = codec;
          t.target_cm = target;
          t.trials = trials[fps].size();
          std::vector<const CorpusPoint*> chosen;
          std::vector<double> relative;
          for (const std::string& clip : trials[fps]) {
            const CorpusPoint* p = pick(fps, codec, clip, target, m);
            if (!p) continue;
            chosen.push_back(p);
            if (const CorpusPoint* r = pick(fps, reference, clip, target, m); r && r->bytes > 0)
              relative.push_back(static_cast<double>(p->bytes) / static_cast<double>(r->bytes));
          }
          t.trials_met = chosen.size();
          t.relative_trials = relative.size();
          t.relative_p10 = percentile_linear(relative, 0.10);
          t.relative_median = percentile_linear(relative, 0.50);
          t.relative_p90 = percentile_linear(relative, 0.90);
          if (t.complete()) {
            double samples = 0, p99_weighted = 0, mean_weighted = 0, decode_ns = 0, sample_ns = 0;
            bool decode_all = true, sample_all = true;
            for (const CorpusPoint* p : chosen) {
              const bool joints = m == ErrorMetric::joints;
              const double n = joints ? static_cast<double>(p->frames * p->error_joints) : static_cast<double>(p->vp_samples);
              t.raw_bytes += p->raw_bytes;
              t.bytes += p->bytes;
              t.frames += p->frames;
              t.max_error_cm = std::max(t.max_error_cm, max_error(*p, m));
              const double p99 = joints ? p->p99_cm : p->vp_p99_cm;
              t.p99_max_cm = std::max(t.p99_max_cm, p99);
              p99_weighted += p99 * n;
              mean_weighted += (joints ? p->mean_error_cm : p->vp_mean_cm) * n;
              samples += n;
              if (p->decode_ns_per_frame) decode_ns += *p->decode_ns_per_frame * static_cast<double>(p->frames);
              else decode_all = false;
              if (p->sample_ns_per_pose) sample_ns += *p->sample_ns_per_pose;
              else sample_all = false;
              t.encode_s += p->encode_ms / 1e3;
            }
            t.ratio = t.bytes ? static_cast<double>(t.raw_bytes) / static_cast<double>(t.bytes) : 0;
            if (samples > 0) {
              t.p99_mean_cm = p99_weighted / samples;
              t.mean_error_cm = mean_weighted / samples;
            }
            if (decode_all && t.frames) t.decode_ns_per_frame = decode_ns / static_cast<double>(t.frames);
            if (sample_all) t.sample_ns_per_pose = sample_ns / static_cast<double>(chosen.size());
          }
          out.push_back(std::move(t));
        }
  return out;
}

}  // namespace bap::report
