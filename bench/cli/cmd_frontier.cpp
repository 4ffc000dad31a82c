// bapbench frontier: every codec over its whole knob range on the chosen clips (bench/runner/frontier.h).
#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <set>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/progress.h"
#include "bench/cli/time_limit.h"
#include "bench/runner/frontier.h"
#include "codecs/common/error.h"
#include "codecs/common/resources.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/profiles.h"
#include "reports/csv.h"
#include "reports/machine_report.h"

namespace bap::cli {
namespace {
namespace fs = std::filesystem;

struct FrontierArgs {
  std::string data, out = "out/frontier", clips, codecs, meters = "perf,rapl";
  double fps = 33, min_time = 0.02;
  int min_reps = 3;
  bool reduced = false, json = false, plots = true;
  std::string wnic = "paper-eq10", cpu = "auto";
  double time_limit = 0;  // seconds; 0: none
  std::string progress = "auto";
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i <= s.size()) {
    auto j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

void run(const FrontierArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const TimeLimit limit(a.time_limit);
  const fs::path data = !a.data.empty() ? fs::path(a.data) : resource_path("data");
  std::vector<bench::ClipSpec> specs = bench::read_clip_manifest(data);
  if (!a.clips.empty()) {
    const auto w = split(a.clips);
    const std::set<std::string> want(w.begin(), w.end());
    std::erase_if(specs, [&](const auto& s) { return !want.count(s.clip) && !want.count(s.motion); });
    if (specs.empty()) throw UsageError("--clips " + a.clips + " matches no clip in " + data.string());
  }
  bench::FrontierOptions fo;
  fo.fps = a.fps;
  fo.reduced = a.reduced;
  fo.codecs = split(a.codecs);
  for (const auto& c : fo.codecs) (void)find_codec(c);  // unknown names are usage errors, before any work
  fo.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  const CpuProfileChoice cpu = choose_cpu_profile(probe_machine().model_name, a.cpu, energy_profile_dir() / "cpu");
  fo.cpu = cpu.profile;
  fo.cpu_unavailable = cpu.why_unavailable;
  fo.stop = limit.predicate();
  const auto meters = split(a.meters);
  bench::RunnerOptions ro;
  ro.counters = std::find(meters.begin(), meters.end(), "perf") != meters.end();
  ro.rapl = std::find(meters.begin(), meters.end(), "rapl") != meters.end();
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  ro.warmup_min = 1;
  ro.max_seconds = std::max(ro.min_seconds, 0.05);
  bench::Runner runner(ro);
  const std::string commit = build_commit();
  nlohmann::json meta = {{"command", command_line()}, {"commit", commit}, {"fps", a.fps}, {"reduced", a.reduced},
                         {"wnic_profile", a.wnic}, {"cpu_profile", fo.cpu ? fo.cpu->name : "none: " + fo.cpu_unavailable}, {"rapl", runner.rapl_status()},
                         {"time_limit_s", a.time_limit}};
  // One unit per grid point: the ETA follows the points, which cost alike within a clip.
  std::size_t points = 0;
  if (fo.codecs.empty())
    for (const auto& e : codec_registry()) points += bench::frontier_grid_of(e, fo.reduced).size();
  for (const auto& n : fo.codecs) points += bench::frontier_grid_of(find_codec(n), fo.reduced).size();
  Progress progress(points * specs.size(), a.progress);
  bool started = false;
  const bench::FrontierRun r = bench::run_frontier(specs, fo, runner, a.out, meta.dump(),
                                                   [&](const std::string& clip, const std::string& stage) {
                                                     if (started) progress.unit_done();
                                                     started = true;
                                                     progress.step(clip, stage);
                                                   });
  progress.finish();
  // The pictures after the CSV/JSON: a failed plot costs only the pictures.
  bench::FrontierPictures pics;
  if (a.plots) pics = bench::plot_frontier(a.out, r.points, commit);
  const std::size_t skipped = r.skipped_clips.size() + r.skipped_points.size();
  auto finish = [&] {
    if (!pics.failure.empty())
      throw IoError(a.out, "pictures missing: " + pics.failure + "; frontier.csv and frontier.json are written");
    if (skipped) {
      std::string what;
      for (const auto& c : r.skipped_clips) what += (what.empty() ? "" : ", ") + c;
      fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} clips and {} points skipped{}{}\n", a.out,
                 a.time_limit, r.skipped_clips.size(), r.skipped_points.size(),
                 what.empty() ? "" : " (clips: ", what.empty() ? "" : what + ")");
      set_exit_code(kExitTimeLimit);
    }
  };
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    std::ifstream in(fs::path(a.out) / "frontier.json");
    fmt::print("{}", std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
    finish();
    return;
  }
  std::set<std::string> codecs, front;
  for (const auto& p : r.points) {
    codecs.insert(p.codec);
    if (p.pareto_max) front.insert(p.clip + ": " + p.codec);
  }
  fmt::print("wrote {}/frontier.csv, frontier.json, frontier_equal_error.csv ({} points, {} codecs, {} clips{}) in {:.1f} s\n",
             a.out, r.points.size(), codecs.size(), specs.size(),
             pics.pictures.empty() ? "" : fmt::format(", {} pictures", pics.pictures.size()), elapsed);
  std::string f;
  for (const auto& s : front) f += (f.empty() ? "" : ", ") + s;
  fmt::print("  Pareto set (max error): {}\n", f);
  finish();
}

const Registration reg(
    "frontier", "every codec over its knob grid: bytes, DEF/max/p99/RMS error, decode cost and energies, Pareto sets",
    [](CLI::App& sub) {
      auto a = std::make_shared<FrontierArgs>();
      sub.add_option("--data", a->data, "folder with clips.csv (default: the installed or source data/)")->type_name("DIR");
      sub.add_option("--clips", a->clips, "only these clips or motions (comma-separated)")->type_name("LIST");
      sub.add_option("--codecs", a->codecs, "only these codecs (comma-separated; default: all)")->type_name("LIST");
      sub.add_option("-o,--out", a->out, "results folder")->type_name("DIR")->capture_default_str();
      sub.add_option("--fps", a->fps, "frame rate to resample to; 0 = the clip's own")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_flag("--reduced", a->reduced, "the coarser grid the main job runs");
      sub.add_flag("--json", a->json, "print frontier.json on stdout");
      sub.add_flag("!--no-plots", a->plots, "skip the pictures (scripts/plot-frontier, gnuplot)");
      sub.add_option("--meters", a->meters, "perf,rapl | perf | rapl | none")->type_name("LIST")->capture_default_str();
      sub.add_option("--min-time", a->min_time, "seconds of timed decode repetitions per point")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--min-reps", a->min_reps, "minimum timed decode repetitions per point")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--wnic-profile", a->wnic, "WNIC profile (energy/profiles/wnic)")->type_name("NAME")->capture_default_str();
      sub.add_option("--cpu-profile", a->cpu, "CPU energy profile used when RAPL is missing (auto: matched to this CPU)")
          ->type_name("NAME|FILE")
          ->capture_default_str();
      add_time_limit_option(sub, a->time_limit);
      add_progress_option(sub, a->progress);
      sub.callback([a] { run(*a); });
    },
    55);

}  // namespace
}  // namespace bap::cli
