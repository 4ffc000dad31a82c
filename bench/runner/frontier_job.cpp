#include "bench/runner/frontier_job.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>

#include "base/atomic_file.h"
#include "base/error.h"
#include "bench/runner/progress.h"
#include "bench/runner/run_record.h"
#include "bench/runner/time_limit.h"
#include "codecs/codec.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/profiles.h"
#include "reports/run_manifest.h"

namespace bap::bench {
namespace fs = std::filesystem;

std::vector<double> parse_rates(const std::string& text) {
  std::vector<double> out;
  for (const std::string& item : split_list(text)) {
    if (item == "native") {
      out.push_back(0);
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || v < 0)
      throw UsageError("--fps takes rates ≥ 0 or 'native', comma-separated, not '" + item + "'");
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  if (out.empty()) throw UsageError("--fps names no rate");
  return out;
}

namespace {

FrontierOptions frontier_options(const FrontierJob& a, const CpuProfileChoice& cpu, const TimeLimit& limit) {
  FrontierOptions fo;
  fo.rates = a.rates;
  fo.fps = fo.rates.front();
  fo.reduced = a.reduced;
  fo.codecs = a.codecs;
  fo.encode_reps = a.encode_reps;
  fo.sample_poses = a.sample_poses;
  fo.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  fo.cpu = cpu.profile;
  fo.cpu_unavailable = cpu.why_unavailable;
  if (a.keep_going) fo.on_skip = [](const SkippedFile& s) { print_skipped(s.error); };
  fo.stop = limit.predicate();
  fo.keep_points = a.json;  // else each clip's points are written and dropped: memory flat over a corpus
  return fo;
}

// One unit per grid point: the ETA follows the points, which cost alike within a clip.
std::size_t grid_points(const FrontierOptions& fo) {
  std::size_t points = 0;
  if (fo.codecs.empty())
    for (const auto& e : codec_registry()) points += e.frontier_grid(fo.reduced).size();
  for (const auto& c : fo.codecs) points += c.grid(fo.reduced).size();
  return points;
}

// The clips that read, and the selection's and the run's skipped files.
struct ClipsRead {
  std::vector<SkippedFile> skipped_files;
  std::set<std::string> failed;
  std::vector<std::string> measured;
};
ClipsRead clips_read(const ClipSelection& sel, const FrontierRun& r) {
  ClipsRead c;
  c.skipped_files = sel.corpus.skipped;
  std::set<std::string> skipped_paths;
  for (const auto& s : r.skipped) {
    c.skipped_files.push_back(s);
    skipped_paths.insert(s.path);
  }
  for (const auto& clip : sel.clips) {
    if (skipped_paths.count(clip.path)) c.failed.insert(clip.clip);
    else c.measured.push_back(clip.clip);
  }
  return c;
}

// machine.json as `tables` writes it, so `bapbench merge` joins frontier shards the same way.
report::RunManifest frontier_manifest(const FrontierJob& a, const FrontierOptions& fo, const Runner& runner,
                                      const RunnerOptions& ro, const CpuProfileChoice& cpu, const FrontierRun& r,
                                      const ClipsRead& read) {
  report::BuildInfo build = a.build;
  build.openmp_threads = omp_get_max_threads();
  report::RunManifest m = report::machine_manifest(build, a.run_options);
  m.meters = meter_record(runner, ro.counters).json;
  m.models = {{"wnic", report::profile_record(find_energy_profile("wnic", a.wnic))}, {"cpu", cpu_model_record(cpu)}};
  m.models["wnic"]["name"] = fo.wnic.name;
  m.options.update(nlohmann::json{{"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", ro.max_seconds},
                                  {"warmup_min", ro.warmup_min}, {"encode_reps", fo.encode_reps},
                                  {"sample_poses", fo.sample_poses},
                                  {"decode_cpu_time_meter", runner.cpu_time_meter()},
                                  {"codecs", a.codec_list.empty() ? "all" : a.codec_list}});
  record_selection(m, a.selection, read.failed, read.skipped_files, a.keep_going);
  if (!r.skipped_clips.empty() || !r.skipped_points.empty()) {  // merge refuses a shard cut short
    report::ManifestTimeLimit t{a.time_limit, true, r.skipped_clips};
    t.skipped.insert(t.skipped.end(), r.skipped_points.begin(), r.skipped_points.end());
    m.time_limit = t;
  }
  m.command = a.command_line;  // a frontier folder has no frame-rate subfolders
  return m;
}

void print_summary(const FrontierJob& a, const FrontierRun& r, const ClipsRead& read, const FrontierPictures& pics,
                   double elapsed) {
  const std::set<std::string>& codecs = r.codecs;
  const std::set<std::string>& front = r.pareto_max;
  const ClipSelection& sel = a.selection;
  fmt::print("wrote {}/frontier.csv, frontier.json, frontier_equal_error.csv, machine.json ({} points, {} codecs, {} clips{}{}) in {:.1f} s\n",
             a.out.string(), r.point_count, codecs.size(), read.measured.size(),
             sel.shard.n > 1 ? fmt::format(" of {}, shard {}", sel.corpus.clips.size(), sel.shard.label()) : "",
             pics.pictures.empty() ? "" : fmt::format(", {} pictures", pics.pictures.size()), elapsed);
  if (!read.skipped_files.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in machine.json)\n", read.skipped_files.size());
  std::string f;
  for (const auto& s : front) f += (f.empty() ? "" : ", ") + s;
  fmt::print("  Pareto set (max error): {}\n", f.empty() ? "(no points)" : f);
}

}  // namespace

FrontierOutcome run_frontier_job(const FrontierJob& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const TimeLimit limit(a.time_limit);
  const fs::path& out = a.out;
  check_output_folder(out, "--out");
  const CpuProfileChoice cpu = choose_cpu_profile(read_machine_info().model_name, a.cpu, energy_profile_dir() / "cpu");
  const FrontierOptions fo = frontier_options(a, cpu, limit);
  RunnerOptions ro = a.meters;
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  ro.warmup_min = 1;
  ro.max_seconds = std::max(ro.min_seconds, a.max_time);
  ro.warmup_max_seconds = std::min(ro.warmup_max_seconds, std::max(a.max_time, ro.min_seconds));
  Runner runner(ro);
  const std::string& commit = a.build.commit;
  const nlohmann::json meta = {
      {"command", a.command_line}, {"commit", commit},
      {"fps", fo.rates.size() == 1 ? nlohmann::json(fo.fps) : nlohmann::json(fo.rates)}, {"reduced", a.reduced},
      {"shard", a.selection.shard.label()}, {"wnic_profile", a.wnic},
      {"cpu_profile", fo.cpu ? fo.cpu->name : "none: " + fo.cpu_unavailable}, {"rapl", runner.rapl_status()},
      {"hwmon", runner.hwmon_status()}, {"battery", runner.battery_status()}, {"time_limit_s", a.time_limit}};
  Progress progress(grid_points(fo) * a.selection.clips.size() * fo.rates.size(), a.progress);
  bool started = false;
  fs::create_directories(out);
  remove_stale_temporaries(out);
  const FrontierRun r = run_frontier(a.selection.clips, fo, runner, out, meta.dump(),
                                     [&](const std::string& clip, const std::string& stage) {
                                       if (started) progress.unit_done();
                                       started = true;
                                       progress.step(clip, stage);
                                     });
  progress.finish();

  const ClipsRead read = clips_read(a.selection, r);
  report::RunManifest manifest = frontier_manifest(a, fo, runner, ro, cpu, r, read);
  manifest.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report::write_manifest(out, manifest);  // marks the folder complete

  // The pictures after the CSV/JSON: a failed plot costs only the pictures.
  FrontierPictures pics;
  if (a.plots) pics = plot_frontier(out, r.clips_written, commit);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    std::ifstream in(out / "frontier.json");
    fmt::print("{}", std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
  } else {
    print_summary(a, r, read, pics, elapsed);
  }
  if (!pics.failure.empty())
    throw IoError(out.string(), "pictures missing: " + pics.failure + "; frontier.csv, frontier.json and machine.json are written");
  const bool cut_short = !r.skipped_clips.empty() || !r.skipped_points.empty();
  if (cut_short) {
    std::string what;
    for (const auto& c : r.skipped_clips) what += (what.empty() ? "" : ", ") + c;
    fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} clips and {} points skipped{}{}\n",
               out.string(), a.time_limit, r.skipped_clips.size(), r.skipped_points.size(),
               what.empty() ? "" : " (clips: ", what.empty() ? "" : what + ")");
  }
  return FrontierOutcome{cut_short};
}

}  // namespace bap::bench
