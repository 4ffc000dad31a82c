#include "bench/runner/tables_job.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <optional>
#include <set>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/resources.h"
#include "base/spawn.h"
#include "bench/runner/frontier.h"
#include "bench/runner/progress.h"
#include "bench/runner/run_record.h"
#include "bench/runner/study.h"
#include "bench/runner/time_limit.h"
#include "codecs/codec.h"
#include "energy/counters.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/machine_state.h"
#include "energy/profiles.h"
#include "reports/run_manifest.h"
#include "reports/summary.h"
#include "reports/tables.h"

namespace bap::bench {
namespace fs = std::filesystem;

TablesOutcome run_tables_job(const TablesJob& a) {
  const std::string& command_line = a.command_line;
  const report::RunOptions& run_options = a.run_options;
  const auto t_start = std::chrono::steady_clock::now();
  const TimeLimit limit(a.time_limit);
  std::vector<std::string> cut_short;  // what --time-limit skipped, "fps33 02_03" or "fps33/frontier ..."
  const fs::path out = a.out;
  check_output_folder(out, "--out");
  if (a.min_reps == 0 && a.min_time == 0)
    throw UsageError("--min-reps 0 with --min-time 0 times nothing; give one of them a positive value");
  const ClipSelection& selection = a.selection;
  const Shard& shard = selection.shard;
  const Corpus& corpus = selection.corpus;
  const std::vector<ClipSpec>& specs = selection.clips;
  std::vector<SkippedFile> skipped = corpus.skipped;
  std::set<std::string> failed;  // clips that failed to parse (--keep-going), skipped at every rate
  const std::string commit = a.build.commit;
  const std::string previous = report::results_commit(out);
  if (!previous.empty() && previous != commit && !a.force)
    throw UsageError(fmt::format("{} holds results of commit {}, this is {}; use another --out or pass --force",
                                 out.string(), previous, commit));

  // Meters
  RunnerOptions ro = a.meters;
  if (!a.events.empty()) ro.events = a.events;
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  if (ro.counters && !a.events.empty()) {
    // A name libpfm4 does not know is a typo, not a machine without that counter.
    CounterGroup probe(ro.events);
    for (const auto& e : probe.events())
      if (e.drop == CounterDrop::unknown_name) throw UsageError("--events: unknown event '" + e.name + "': " + e.reason);
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  ro.max_seconds = std::max(a.max_time, a.min_time);
  ro.target_ci = a.target_ci / 100.0;
  ro.pin_cpu = a.pin_cpu;
  Runner runner(ro);

  StudyOptions so;
  so.params.nd_min = a.nd_min;
  so.params.nd_step = a.nd_step;
  so.params.max_nd_values = a.max_nd_values;
  so.search_reps = a.search_reps;
  so.params.closed_loop = a.closed_loop;
  so.codecs = a.codecs;
  so.decoders = study_decoders(a.decoder);  // UsageError when no codec has it, or this CPU lacks it
  so.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  const MachineInfo host = read_machine_info();
  CpuProfileChoice cpu_choice = choose_cpu_profile(host.model_name, a.cpu, energy_profile_dir() / "cpu");
  so.cpu = cpu_choice.profile;
  so.cpu_unavailable = cpu_choice.why_unavailable;
  so.bus = load_bus_profile(find_energy_profile("bus", a.bus));

  struct RunSpec { std::string folder, title; double fps; };
  std::vector<RunSpec> runs;
  if (a.fps > 0) runs.push_back({fmt::format("fps{}", report::format_number(a.fps, 3)),
                                 fmt::format("{} fps (the paper's setting)", report::format_number(a.fps, 3)), a.fps});
  if (a.native) runs.push_back({"native", "native rate (120 fps CMU capture)", 0});
  if (runs.empty()) throw UsageError("nothing to run: --fps 0 with --no-native");
  // Every option is checked: only now is the folder made.
  fs::create_directories(out);
  remove_stale_temporaries(out);

  // The machine's state before the timed work, once every option has been checked: said now when busy, and
  // kept in machine.json and summary.md.
  StateSnapshot state_first;
  const MachineState start_state = watch_state("/", 0.25, 6, &state_first);
  const int online_cpus = static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  std::string busy_why;
  const bool busy_at_start = state_busy(state_first, start_state, online_cpus, &busy_why);
  const std::string start_line = describe_state(state_first, start_state);
  if (busy_at_start && parse_progress_mode(a.progress) != ProgressMode::never)  // --progress never: silent
    fmt::print(stderr,
               "bapbench: {}: the machine is busy ({}): {}. Every timed sample records the machine's state; "
               "`bapbench compare` gives no verdict where two runs' states differ. Rerun on an idle machine for "
               "figures to keep.\n",
               out.string(), busy_why, start_line);

  Progress progress(runs.size() * specs.size(), a.progress);
  std::vector<report::SummaryRun> summary;
  for (const auto& r : runs) {
    report::SummaryRun sr;
    sr.folder = r.folder;
    sr.title = r.title;
    so.fps = r.fps;
    // Clips are prepared in batches; each batch's decodes are then timed in rounds across its clips.
    constexpr std::size_t kBatch = 8;
    std::vector<PreparedClip> batch;
    auto step = [&](const std::string& clip, const std::string& st) { progress.step(r.folder + " " + clip, st); };
    auto time_batch = [&] {
      measure_decode_rounds(batch, so, runner, a.decode_rounds, step);
      for (auto& p : batch) sr.clips.push_back(std::move(p.study));
      batch.clear();
    };
    for (const auto& spec : specs) {
      if (failed.count(spec.clip)) continue;
      if (limit.passed()) {
        cut_short.push_back(r.folder + " " + spec.clip);
        progress.unit_done();
        continue;
      }
      try {
        batch.push_back(prepare_clip(spec, so, step));
      } catch (const InputError& e) {
        if (!a.keep_going) throw;
        progress.finish();
        print_skipped(e.what());
        skipped.push_back({spec.path, e.what()});
        failed.insert(spec.clip);
      }
      progress.unit_done();
      if (batch.size() == kBatch) time_batch();
    }
    if (!batch.empty()) time_batch();
    fs::create_directories(out / r.folder);
    remove_stale_temporaries(out / r.folder);
    report::write_tables(out / r.folder, sr.clips);
    summary.push_back(std::move(sr));
  }
  progress.finish();

  // The reduced frontier (bench/runner/frontier.h) at the first rate, with its own short timings.
  std::string frontier_md;
  std::optional<FrontierRun> frontier;
  const std::string frontier_folder = runs.front().folder + "/frontier";
  double frontier_s = 0;
  if (a.frontier && limit.passed()) {
    cut_short.push_back(frontier_folder + " (the whole reduced frontier)");
  } else if (a.frontier) {
    const auto tf = std::chrono::steady_clock::now();
    FrontierOptions fo;
    fo.fps = runs.front().fps;
    fo.reduced = true;
    fo.encode_reps = 2;
    fo.wnic = so.wnic;
    fo.cpu = so.cpu;
    fo.cpu_unavailable = so.cpu_unavailable;
    fo.stop = limit.predicate();
    RunnerOptions fro = ro;
    fro.min_seconds = std::min(a.min_time, 0.01);
    fro.min_reps = 3;
    fro.warmup_min = 1;
    fro.max_seconds = 0.02;
    // Its points are timed briefly; the whole-machine windows (4 × --energy-window per decode) are for
    // Table 2 and `bapbench frontier --meters hwmon,battery`.
    fro.hwmon = fro.battery = false;
    Runner frunner(fro);
    const std::string& folder = frontier_folder;
    nlohmann::json meta = {{"command", command_line}, {"commit", commit}, {"fps", fo.fps}, {"reduced", true}};
    std::vector<ClipSpec> fspecs;  // the clips that read (--keep-going skips the others)
    for (const auto& sp : specs)
      if (!failed.count(sp.clip)) fspecs.push_back(sp);
    frontier = run_frontier(fspecs, fo, frunner, out / folder, meta.dump(),
                                   [&](const std::string& clip, const std::string& st) {
                                     progress.step(folder + " " + clip, st);
                                   });
    progress.finish();
    for (const auto& c : frontier->skipped_clips) cut_short.push_back(folder + " " + c + " (every point)");
    for (const auto& p : frontier->skipped_points) cut_short.push_back(folder + " " + p);
    frontier_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
  }
  // The frontier's section of summary.md, with the pictures drawn so far (none before plotting).
  auto frontier_section = [&](const std::vector<std::string>& pictures) {
    if (!frontier) return;
    std::vector<std::string> pics;
    for (const auto& p : pictures) pics.push_back(frontier_folder + "/" + p);
    frontier_md = report::frontier_markdown(frontier->points, frontier->table, pics,
                                            fmt::format("Frontier (reduced grid, {}; `{}/frontier.csv`; {:.1f} s)",
                                                        runs.front().title, frontier_folder, frontier_s));
  };
  frontier_section({});

  // machine.json
  report::BuildInfo build = a.build;
  build.openmp_threads = omp_get_max_threads();
  nlohmann::json mj = report::machine_json(build, run_options);
  MeterRecord meters_used = meter_record(runner, ro.counters);
  std::vector<std::string> meter_lines = meters_used.lines;
  std::string loops;
  for (const auto& [codec, path] : so.decoders) loops += fmt::format("{}{}: {}", loops.empty() ? "" : ", ", codec, path);
  meter_lines.push_back(fmt::format("Decoder loops: {} (--decoder {})", loops, a.decoder));
  mj["meters"] = meters_used.json;
  const nlohmann::json cpu_model = cpu_model_record(cpu_choice);
  mj["models"] = {{"wnic", report::profile_record(find_energy_profile("wnic", a.wnic))},
                  {"cpu", cpu_model},
                  {"bus", report::profile_record(find_energy_profile("bus", a.bus))}};
  mj["models"]["wnic"]["name"] = so.wnic.name;
  mj["models"]["bus"]["name"] = so.bus.name;
  // What the run resolved, beside the command line's options that machine_json recorded.
  mj["options"].update(nlohmann::json{{"fps", a.fps}, {"native", a.native}, {"nd_min", a.nd_min}, {"nd_step", a.nd_step},
                   {"max_nd_values", a.max_nd_values}, {"closed_loop", a.closed_loop}, {"meters", a.meter_list},
                   {"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", ro.max_seconds},
                   {"decode_rounds", a.decode_rounds},
                   {"target_ci_pct", a.target_ci}, {"pin_cpu", a.pin_cpu}, {"decode_cpu_time_meter", runner.cpu_time_meter()},
                   {"threads", omp_get_max_threads()}, {"codecs", a.codecs.empty() ? std::string("all") : fmt::format("{}", fmt::join(a.codecs, ","))},
                   {"decoders", so.decoders}});
  mj.update(selection_record(selection, failed, skipped, a.keep_going));
  mj["folders"] = nlohmann::json::array();
  for (const auto& r : runs) mj["folders"].push_back(r.folder);
  mj["command"] = command_line;
  mj["machine_state"] = machine_state_json(state_first, start_state, &thread_scheduler_events());
  mj["machine_state"]["at_start"]["busy"] = busy_at_start ? nlohmann::json(busy_why) : nlohmann::json(false);
  mj["machine_state"]["decode_rounds"] = nlohmann::json::array();
  for (const auto& sr : summary)
    for (const auto& c : sr.clips)
      for (std::size_t k = 0; k < c.decode_states.size(); ++k) {
        const MachineState& st = c.decode_states[k];
        auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
        mj["machine_state"]["decode_rounds"].push_back(
            {{"folder", sr.folder}, {"clip", c.clip}, {"round", k + 1}, {"seconds", st.seconds},
             {"steal_pct", opt(st.steal_pct)}, {"load_1min", opt(st.load_1min)},
             {"running_tasks", opt(st.running_tasks)}, {"cpu_mhz", opt(st.cpu_mhz)}, {"why_missing", st.why}});
      }
  mj["time_limit"] = {{"seconds", a.time_limit}, {"cut_short", !cut_short.empty()}, {"skipped", cut_short}};

  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  mj["elapsed_s"] = elapsed;
  const auto& machine = mj["machine"]["cpu"];
  std::string machine_line = fmt::format("{} ({} logical CPUs), commit {}", machine.value("model_name", std::string("?")),
                                         machine.value("logical_cpus", 0), commit.substr(0, 12));
  auto write_summary = [&](const std::string& plots_note) {
    const std::string state_note =
        busy_at_start ? fmt::format("**The machine was busy when this run started** ({}): {}. Each sample's state "
                                    "is in `samples.csv`; `bapbench compare` gives no verdict where two runs' states "
                                    "differ.\n\n",
                                    busy_why, start_line)
                      : fmt::format("Machine state at the start: {} (not busy).\n\n", start_line);
    std::string md =
        report::summary_markdown(summary, meter_lines, command_line, machine_line, elapsed, plots_note, state_note);
    if (shard.n > 1)
      md += fmt::format("\n## Shard\n\nShard {} of the {} clips of {} ({} here); `bapbench merge` joins the shards.\n",
                        shard.label(), corpus.clips.size(), corpus.root.string(), specs.size() - failed.size());
    if (!skipped.empty()) {
      md += "\n## Skipped files (--keep-going)\n\n";
      for (const auto& sk : skipped) md += "- `" + sk.error + "`\n";
    }
    if (!cut_short.empty()) {
      md += fmt::format("\n## Cut short (--time-limit {:g} s)\n\nThe run passed its time limit and started no new work "
                        "after it; the tables hold the clips measured before. Skipped ({}):\n\n",
                        a.time_limit, cut_short.size());
      for (const auto& c : cut_short) md += "- " + c + "\n";
    }
    write_file_atomic(out / "summary.md", md + frontier_md);
  };
  // summary.md and machine.json first: a plotting failure never costs the results.
  write_summary(a.plots ? "The pictures are being drawn (scripts/plot); if this line stays, plotting was interrupted." : "");
  report::write_manifest(out, report::RunManifest::from_json(mj, (out / "machine.json").string()));  // marks the folder complete

  std::string plot_failure;
  if (a.plots) {
    const std::string plot = resource_path("scripts/plot").string();
    for (auto& sr : summary) {
      std::string clip_map;
      for (const auto& c : sr.clips) clip_map += (clip_map.empty() ? "" : ",") + c.motion + "=" + c.clip;
      SpawnOptions so_plot;
      so_plot.out = SpawnOptions::Stream::to_stderr;
      const SpawnResult pr = spawn({plot, (out / sr.folder).string(), "--commit", commit.substr(0, 12), "--rate", sr.title,
                                    "--clips", clip_map},
                                   so_plot);
      if (!pr.ok()) {
        plot_failure = !pr.error.empty() ? pr.error
                                         : fmt::format("{} exited with status {} on {}/", plot, pr.exit_code, sr.folder);
        break;
      }
      for (const auto& c : sr.clips)
        for (const char* fig : {"fig4", "fig4_level", "fig6", "fig5"}) {
          const std::string f = fig;
          std::string rel = f == "fig4_level" ? sr.folder + "/fig4_" + c.motion + "_level.png"
                                              : sr.folder + "/" + f + "_" + c.motion + ".png";
          if (fs::exists(out / rel)) sr.pictures.push_back(rel);
        }
    }
    if (plot_failure.empty() && frontier) {  // the frontier's pictures, after its CSV and summary.md
      const FrontierPictures fp = plot_frontier(out / frontier_folder, frontier->points, commit);
      if (!fp.failure.empty()) plot_failure = fp.failure + " on " + frontier_folder + "/";
      else frontier_section(fp.pictures);
    }
    if (!plot_failure.empty()) {
      for (auto& sr : summary) sr.pictures.clear();
      frontier_section({});
      write_summary("The pictures are missing: " + plot_failure +
                    " (scripts/plot needs gnuplot; scripts/setup installs gnuplot-nox). Every table and CSV is complete.");
    } else {
      write_summary("");
    }
  }
  if (a.json) {
    nlohmann::json j = {{"out", out.string()}, {"folders", mj["folders"]}, {"clips", specs.size()},
                        {"busy_at_start", mj["machine_state"]["at_start"]["busy"]},
                        {"elapsed_s", elapsed}, {"git_commit", commit}, {"meters", meter_lines},
                        {"plots", !a.plots ? nlohmann::json("not requested")
                                           : plot_failure.empty() ? nlohmann::json("drawn")
                                                                  : nlohmann::json("missing: " + plot_failure)},
                        {"cut_short", !cut_short.empty()}, {"skipped_by_time_limit", cut_short}};
    j["tables"] = table_rows_json(out, mj["folders"].get<std::vector<std::string>>());
    fmt::print("{}\n", j.dump(2));
  } else {
  fmt::print("wrote {} (", out.string());
  for (std::size_t i = 0; i < runs.size(); ++i) fmt::print("{}{}/", i ? ", " : "", runs[i].folder);
  fmt::print(", summary.md, machine.json) for {} clips{} in {:.1f} s\n", specs.size() - failed.size(),
             shard.n > 1 ? " (shard " + shard.label() + ")" : std::string(), elapsed);
  if (!skipped.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in summary.md and machine.json)\n",
               skipped.size());
  for (const auto& l : meter_lines) fmt::print("  {}\n", l);
  }
  if (!plot_failure.empty())
    throw IoError(out.string(), "plots missing: " + plot_failure + "; summary.md, machine.json and the CSVs are written");
  if (!cut_short.empty()) {
    fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} skipped (listed in summary.md)\n", out.string(),
               a.time_limit, cut_short.size());
  }
  return TablesOutcome{!cut_short.empty()};
}

}  // namespace bap::bench
