#include "bench/runner/frontier.h"

#include "bench/runner/corpus.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>

#include "codecs/codec.h"
#include "codecs/common/error.h"
#include "codecs/common/resources.h"
#include "codecs/common/spawn.h"
#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"

namespace bap::bench {

std::string settings_label(const CodecOptions& o) {
  std::string s;
  for (const auto& [k, v] : o) s += fmt::format("{}{}={}", s.empty() ? "" : ";", k, v);
  return s.empty() ? "default" : s;
}

std::vector<CodecOptions> frontier_grid_of(const CodecEntry& codec, bool reduced) {
  if (codec.frontier_grid) {
    auto g = codec.frontier_grid(reduced);
    if (!g.empty()) return g;
  }
  std::vector<CodecOptions> g;
  if (codec.name == "bapindex") {
    // Open and closed loop, b = 3..8, byte and packed indices, FDF 0, 6, 12 (reduced: b 4, 6, 8 bytes; FDF 0).
    for (int closed = 0; closed <= 1; ++closed)
      for (int bits = 3; bits <= 8; ++bits)
        for (int pack = 0; pack <= 1; ++pack)
          for (int fdf : {0, 6, 12}) {
            if (reduced && (bits % 2 || pack || fdf)) continue;
            CodecOptions o{{"bits", std::to_string(bits)}, {"fdf", std::to_string(fdf)}};
            if (closed) o.emplace("closed-loop", std::string(1, '1'));
            if (pack) o.emplace("pack", std::string(1, '1'));
            g.push_back(std::move(o));
          }
  } else if (codec.name == "mpeg4" || codec.name == "mpeg4-fast") {
    for (int s = reduced ? 4 : 1; s <= 4096; s *= reduced ? 4 : 2) g.push_back({{"step", std::to_string(s)}});
  }
  return g;
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The one place the frontier reads the runner's decode figures.
void fill_decode_cost(report::FrontierPoint& p, Runner& runner, const std::string& label, const Codec& codec,
                      const Encoded& enc, const MotionMatrix& reference, const FrontierOptions& opt) {
  MotionMatrix out(reference.rows(), reference.cols());
  const OpMeasurement op = measure_decode(runner, label, codec, enc.bytes, reference, out);
  p.decode_reps = op.reps;
  std::vector<double> wall = op.wall.per_frame;
  if (!wall.empty()) {
    std::sort(wall.begin(), wall.end());
    p.ns_per_frame_min = wall.front();
    p.ns_per_frame_max = wall.back();
    p.ns_per_frame_median = wall.size() % 2 ? wall[wall.size() / 2] : (wall[wall.size() / 2 - 1] + wall[wall.size() / 2]) / 2;
  }
  p.cost_per_frame = op.cost_per_frame();
  p.cycles_per_frame = op.cycles_per_frame();
  // The CPU energy model counts cycles: perf core cycles where measured, else the TSC's reference ticks.
  const Measurement& core = p.cycles_per_frame;
  const Measurement model_cycles = core.value ? core : op.tsc_ticks_per_frame();
  p.instructions_per_frame = op.instructions_per_frame();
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

}  // namespace

std::vector<report::FrontierPoint> frontier_clip(const ClipSpec& spec, const FrontierOptions& opt, Runner& runner,
                                                 const ProgressFn& progress, std::vector<std::string>* skipped) {
  Motion m = read_clip(spec);  // AMC with its ASF, or BVH
  if (opt.fps > 0 && opt.fps < m.fps) m = resample(m, opt.fps);
  ForwardKinematics fk(m.skeleton);
  const JointPositions original = fk.positions(m.X);

  std::vector<const CodecEntry*> entries;
  if (opt.codecs.empty()) {
    for (const auto& e : codec_registry()) entries.push_back(&e);
  } else {
    for (const auto& n : opt.codecs) entries.push_back(&find_codec(n));
  }
  std::vector<report::FrontierPoint> out;
  for (const CodecEntry* e : entries) {
    const auto grid = frontier_grid_of(*e, opt.reduced);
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
      Encoded enc = codec->encode(m);
      std::vector<double> ms;
      for (int r = 0; r < std::max(1, opt.encode_reps); ++r) {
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
  for (const auto& c : clips) {
    if (opt.stop && opt.stop()) {
      r.skipped_clips.push_back(c.clip);
      continue;
    }
    std::vector<report::FrontierPoint> pts;
    try {
      pts = frontier_clip(c, opt, runner, progress, &r.skipped_points);
    } catch (const InputError& e) {
      if (!opt.on_skip) throw;
      r.skipped.push_back({c.path, e.what()});
      opt.on_skip(r.skipped.back());
      continue;
    }
    r.points.insert(r.points.end(), std::make_move_iterator(pts.begin()), std::make_move_iterator(pts.end()));
  }
  report::mark_pareto(r.points);
  r.table = report::equal_error_table(r.points);
  std::filesystem::create_directories(out);
  std::string meta = meta_json_text;
  if (!r.skipped_clips.empty() || !r.skipped_points.empty()) {  // frontier.json says it was cut short
    nlohmann::json m = nlohmann::json::parse(meta_json_text);
    m["cut_short"] = {{"skipped_clips", r.skipped_clips}, {"skipped_points", r.skipped_points}};
    meta = m.dump();
  }
  report::write_frontier(out, r.points, r.table, meta);
  return r;
}

FrontierPictures plot_frontier(const std::filesystem::path& out, const std::vector<report::FrontierPoint>& points,
                               const std::string& commit) {
  std::vector<std::string> clips;
  for (const auto& p : points)
    if (std::find(clips.begin(), clips.end(), p.clip) == clips.end()) clips.push_back(p.clip);
  FrontierPictures pics;
  try {
    pics.pictures = report::plot_frontier(out, clips, commit);
  } catch (const IoError& e) {
    pics.failure = e.what();
  }
  return pics;
}

}  // namespace bap::bench
