#include "bench/runner/frontier.h"

#include "bench/runner/corpus.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <random>
#include <stdexcept>

#include "codecs/codec.h"
#include "base/error.h"
#include "base/resources.h"
#include "base/spawn.h"
#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "codecs/motion/virtual_points.h"

namespace bap::bench {

std::string settings_label(const CodecOptions& o) {
  std::string s;
  for (const auto& [k, v] : o) s += fmt::format("{}{}={}", s.empty() ? "" : ";", k, v);
  return s.empty() ? "default" : s;
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Spread of a per-frame series.
void spread(const std::vector<double>& v, double& lo, double& hi) {
  if (v.empty()) return;
  lo = *std::min_element(v.begin(), v.end());
  hi = *std::max_element(v.begin(), v.end());
}

// The one place the frontier reads the runner's decode figures.
void fill_decode_cost(report::FrontierPoint& p, Runner& runner, const std::string& label, const Codec& codec,
                      const Encoded& enc, const MotionMatrix& reference, const FrontierOptions& opt) {
  MotionMatrix out(reference.rows(), reference.cols());
  const OpMeasurement op = measure_decode(runner, label, codec, enc.bytes, reference, out);
  p.decode_reps = op.reps;
  std::vector<double> wall = op.wall.values;
  if (!wall.empty()) {
    std::sort(wall.begin(), wall.end());
    p.ns_per_frame_min = wall.front();
    p.ns_per_frame_max = wall.back();
    p.ns_per_frame_median = wall.size() % 2 ? wall[wall.size() / 2] : (wall[wall.size() / 2 - 1] + wall[wall.size() / 2]) / 2;
  }
  p.cost_per_frame = op.cost_per_frame();
  p.cycles_per_frame = op.cycles_per_frame();
  p.cpu_ns_per_frame = op.cpu_ns_per_frame();
  spread(op.cpu.values, p.cpu_ns_per_frame_min, p.cpu_ns_per_frame_max);
  // The CPU energy model counts cycles: perf core cycles where measured, else the TSC's reference ticks.
  const Measurement& core = p.cycles_per_frame;
  const Measurement model_cycles = core.value ? core : op.tsc_ticks_per_frame();
  p.instructions_per_frame = op.instructions_per_frame();
  p.hwmon_energy_per_frame = op.hwmon_energy_per_frame_J();
  p.battery_energy_per_frame = op.battery_energy_per_frame_J();
  if (op.hwmon_energy) p.hwmon_uncertainty_per_frame = op.hwmon_energy->uncertainty_per_frame_J;
  if (op.battery_energy) p.battery_uncertainty_per_frame = op.battery_energy->uncertainty_per_frame_J;
  const Measurement rapl = op.rapl_energy_per_frame_J();
  if (rapl.value) {
    p.decode_energy_per_frame = rapl;
  } else if (!opt.cpu) {
    p.decode_energy_per_frame =
        Measurement::unavailable("energy_per_frame", "J", opt.cpu_unavailable + "; RAPL " + rapl.provenance.detail);
  } else if (model_cycles.value) {
    p.decode_energy_per_frame =
        cpu_energy(*opt.cpu, model_cycles.value, core.value ? CycleKind::core : CycleKind::tsc_reference,
                   model_cycles.provenance.label() + "; RAPL " + rapl.provenance.detail, "energy_per_frame");
  } else {
    p.decode_energy_per_frame = Measurement::unavailable("energy_per_frame", "J",
                                                         "no cycle count to model from; RAPL " + rapl.provenance.detail);
  }
}

// Single poses through Codec::sampler, over a fixed pseudo-random sequence of frames, under the
// runner (its frames are the poses); the last pose must equal its row of the full decode.
void fill_sample_cost(report::FrontierPoint& p, Runner& runner, const std::string& label, const Codec& codec,
                      const Encoded& enc, const MotionMatrix& decoded, const FrontierOptions& opt) {
  p.sample_cost = codec.sample_cost();
  if (opt.sample_poses <= 0) {
    p.sample_ns_per_pose = Measurement::unavailable("sample_ns_per_pose", "ns", "sampling not measured (no poses)");
    return;
  }
  const auto sampler = codec.sampler(enc.bytes, label);
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<Eigen::Index> pick(0, decoded.rows() - 1);
  std::vector<Eigen::Index> ts(static_cast<std::size_t>(opt.sample_poses));
  for (auto& t : ts) t = pick(rng);
  std::vector<float> pose(static_cast<std::size_t>(decoded.cols()));
  const OpMeasurement op = runner.run(
      label + " sample", [&] { for (Eigen::Index t : ts) sampler->sample(t, pose); }, ts.size(), ts.size() * pose.size());
  if (std::memcmp(pose.data(), decoded.row(ts.back()).data(), pose.size() * sizeof(float)) != 0)
    throw std::runtime_error("sampled pose of " + label + " differs from its row of the full decode");
  p.sample_ns_per_pose = op.cpu_ns_per_frame();
  p.sample_ns_per_pose.name = "sample_ns_per_pose";
  p.sample_reps = op.reps;
  spread(op.cpu.values, p.sample_ns_min, p.sample_ns_max);
}

}  // namespace

std::vector<report::FrontierPoint> frontier_clip(const ClipSpec& spec, const FrontierOptions& opt, Runner& runner,
                                                 const ProgressFn& progress, std::vector<std::string>* skipped) {
  Motion m = read_clip(spec);  // AMC with its ASF, or BVH
  if (opt.fps > 0 && opt.fps < m.fps) m = resample(m, opt.fps);
  ForwardKinematics fk(m.skeleton);
  const JointPositions original = fk.positions(m.X);

  std::vector<CodecChoice> choices = opt.codecs;
  if (choices.empty())
    for (const auto& e : codec_registry()) choices.push_back({e.name, &e, {}});
  std::vector<report::FrontierPoint> out;
  for (const CodecChoice& choice : choices) {
    const CodecEntry* e = choice.entry;
    const auto grid = choice.grid(opt.reduced);
    for (const auto& o : grid) {
      if (opt.stop && opt.stop()) {  // --time-limit: no new point; the ones measured stay
        if (skipped) skipped->push_back(fmt::format("{} {} {}", spec.clip, e->name, settings_label(o)));
        continue;
      }
      if (progress) progress(spec.clip, fmt::format("{} {}", e->name, settings_label(o)));
      report::FrontierPoint p;
      p.clip = spec.clip;
      p.motion = spec.motion;
      p.codec = e->name;
      p.settings = settings_label(o);
      p.fps = m.fps;
      p.duration_s = m.duration_s();
      p.frames = static_cast<std::size_t>(m.frames());
      const auto codec = e->create(o);
      p.params = codec->describe();
      const int encodes = std::max(1, opt.encode_reps);
      Encoded enc;
      if (encodes > 1) enc = codec->encode(m);  // warm-up; a single encode (corpus runs) is timed cold
      std::vector<double> ms;
      for (int r = 0; r < encodes; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        enc = codec->encode(m);
        ms.push_back(ms_since(t0));
      }
      std::sort(ms.begin(), ms.end());
      p.encode_ms_median = ms.size() % 2 ? ms[ms.size() / 2] : (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]) / 2;
      p.encode_ms_min = ms.front();
      p.encode_reps = ms.size();
      p.bytes = enc.bytes.size();
      MotionMatrix decoded(m.frames(), m.dofs());
      const std::string label = fmt::format("{} {} {}", spec.clip, e->name, p.settings);
      codec->decode(enc.bytes, decoded, label);
      const Distortion d = distortion(original, fk.positions(decoded), m.skeleton.metres_per_unit);
      p.max_error_cm = d.max_cm();
      p.def_cm = d.def_cm();
      p.p99_cm = d.p99_cm();
      p.rms_cm = d.rms_cm();
      p.raw_bytes = static_cast<std::size_t>(m.X.size()) * sizeof(float);
      p.error_joints = static_cast<std::size_t>(fk.joints());
      p.mean_error_cm = p.error_joints ? p.def_cm / static_cast<double>(p.error_joints) : 0;
      const VirtualPointError vp = virtual_point_error(fk, m.X, decoded, m.skeleton.metres_per_unit);
      p.vp_max_error_cm = vp.max_cm;
      p.vp_p99_cm = vp.p99_cm;
      p.vp_mean_cm = vp.mean_cm;
      p.vp_samples = vp.samples;
      for (const WnicEnergy& w : wnic_energy_all(opt.wnic, p.bytes, p.duration_s)) {
        report::WnicFigure f;
        f.bandwidth_bps = w.bandwidth_bps;
        f.bandwidth_label = format_bandwidth(w.bandwidth_bps);
        f.energy_mJ = w.energy_mJ;
        f.realtime = w.realtime;
        f.source = w.provenance.label();
        p.wnic.push_back(std::move(f));
      }
      fill_decode_cost(p, runner, label, *codec, enc, decoded, opt);
      fill_sample_cost(p, runner, label, *codec, enc, decoded, opt);
      p.callgrind_instructions_per_frame =
          Measurement::unavailable("instructions_per_frame", "instructions", "callgrind not run (--instructions)");
      out.push_back(std::move(p));
    }
  }
  return out;
}

FrontierRun run_frontier(const std::vector<ClipSpec>& clips, const FrontierOptions& opt, Runner& runner,
                         const std::filesystem::path& out, const std::string& meta_json_text,
                         const ProgressFn& progress) {
  FrontierRun r;
  std::filesystem::create_directories(out);
  // A clip's points are compared with its own only (Pareto sets and equal-error cells are per clip and
  // rate), so each clip is marked, tabled and written when done, and dropped unless kept.
  report::FrontierWriter writer(out);
  for (const auto& c : clips) {
    if (opt.stop && opt.stop()) {
      r.skipped_clips.push_back(c.clip);
      continue;
    }
    std::vector<report::FrontierPoint> pts;
    try {
      for (double rate : opt.rates.empty() ? std::vector<double>{opt.fps} : opt.rates) {
        FrontierOptions at = opt;
        at.fps = rate;
        std::vector<report::FrontierPoint> more = frontier_clip(c, at, runner, progress, &r.skipped_points);
        pts.insert(pts.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
      }
    } catch (const InputError& e) {
      if (!opt.on_skip) throw;
      r.skipped.push_back({c.path, e.what()});
      opt.on_skip(r.skipped.back());
      continue;
    }
    report::mark_pareto(pts);
    std::vector<report::EqualErrorCell> cells = report::equal_error_table(pts);
    writer.add(pts, cells);
    r.point_count += pts.size();
    if (!pts.empty()) r.clips_written.push_back(c.clip);
    for (const auto& p : pts) {
      r.codecs.insert(p.codec);
      if (p.pareto_max) r.pareto_max.insert(p.clip + ": " + p.codec);
    }
    if (opt.keep_points) {
      r.points.insert(r.points.end(), std::make_move_iterator(pts.begin()), std::make_move_iterator(pts.end()));
      r.table.insert(r.table.end(), std::make_move_iterator(cells.begin()), std::make_move_iterator(cells.end()));
    }
  }
  std::string meta = meta_json_text;
  if (!r.skipped_clips.empty() || !r.skipped_points.empty()) {  // frontier.json says it was cut short
    nlohmann::json m = nlohmann::json::parse(meta_json_text);
    m["cut_short"] = {{"skipped_clips", r.skipped_clips}, {"skipped_points", r.skipped_points}};
    meta = m.dump();
  }
  writer.finish(meta);
  return r;
}

FrontierPictures plot_frontier(const std::filesystem::path& out, const std::vector<report::FrontierPoint>& points,
                               const std::string& commit) {
  std::vector<std::string> clips;
  for (const auto& p : points)
    if (std::find(clips.begin(), clips.end(), p.clip) == clips.end()) clips.push_back(p.clip);
  return plot_frontier(out, clips, commit);
}

FrontierPictures plot_frontier(const std::filesystem::path& out, const std::vector<std::string>& clips,
                               const std::string& commit) {
  FrontierPictures pics;
  try {
    pics.pictures = report::plot_frontier(out, clips, commit);
  } catch (const IoError& e) {
    pics.failure = e.what();
  }
  return pics;
}

}  // namespace bap::bench
