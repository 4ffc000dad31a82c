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

namespace {

struct RateRun {
  std::string folder, title;
  double fps;
};

// What the options resolve to: checked whole before the output folder is made.
struct TablesPlan {
  RunnerOptions meters;
  StudyOptions study;
  CpuProfileChoice cpu_choice;
  std::vector<RateRun> rates;
};

// The machine's state before the timed work: kept in machine.json and summary.md.
struct StartState {
  StateSnapshot first;
  MachineState state;
  bool busy = false;
  std::string why, line;
};

// The rates' tables: per rate the clips measured, and what failed or was skipped.
struct RatesDone {
  std::vector<report::SummaryRun> summary;
  std::set<std::string> failed;  // clips that failed to parse (--keep-going), skipped at every rate
  std::vector<SkippedFile> skipped;
  std::vector<std::string> cut_short;  // what --time-limit skipped, "fps33 02_03" or "fps33/frontier ..."
};

struct ReducedFrontier {
  std::optional<FrontierRun> run;
  std::string folder;  // "<first rate>/frontier"
  double seconds = 0;
};

RunnerOptions check_meters(const TablesJob& a) {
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
  ro.max_seconds = std::max(a.max_time, a.min_time);
  ro.target_ci = a.target_ci / 100.0;
  ro.pin_cpu = a.pin_cpu;
  return ro;
}

TablesPlan check_tables_job(const TablesJob& a) {
  check_output_folder(a.out, "--out");
  if (a.min_reps == 0 && a.min_time == 0)
    throw UsageError("--min-reps 0 with --min-time 0 times nothing; give one of them a positive value");
  const std::string previous = report::results_commit(a.out);
  if (!previous.empty() && previous != a.build.commit && !a.force)
    throw UsageError(fmt::format("{} holds results of commit {}, this is {}; use another --out or pass --force",
                                 a.out.string(), previous, a.build.commit));
  TablesPlan plan;
  plan.meters = check_meters(a);
  StudyOptions& so = plan.study;
  so.params.nd_min = a.nd_min;
  so.params.nd_step = a.nd_step;
  so.params.max_nd_values = a.max_nd_values;
  so.search_reps = a.search_reps;
  so.params.closed_loop = a.closed_loop;
  so.codecs = a.codecs;
  so.fixed_rows = a.fixed_rows;
  so.decoders = study_decoders(a.decoder);  // UsageError when no codec has it, or this CPU lacks it
  so.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  plan.cpu_choice = choose_cpu_profile(read_machine_info().model_name, a.cpu, energy_profile_dir() / "cpu");
  so.cpu = plan.cpu_choice.profile;
  so.cpu_unavailable = plan.cpu_choice.why_unavailable;
  so.bus = load_bus_profile(find_energy_profile("bus", a.bus));
  if (a.fps > 0)
    plan.rates.push_back({fmt::format("fps{}", report::format_number(a.fps, 3)),
                          fmt::format("{} fps (the paper's setting)", report::format_number(a.fps, 3)), a.fps});
  if (a.native) plan.rates.push_back({"native", "native rate (120 fps CMU capture)", 0});
  if (plan.rates.empty()) throw UsageError("nothing to run: --fps 0 with --no-native");
  return plan;
}

// Said now when busy (unless --progress never), and kept in machine.json and summary.md.
StartState read_start_state(const TablesJob& a) {
  StartState s;
  s.state = watch_state("/", 0.25, 6, &s.first);
  const int online_cpus = static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  s.busy = state_busy(s.first, s.state, online_cpus, &s.why);
  s.line = describe_state(s.first, s.state);
  if (s.busy && parse_progress_mode(a.progress) != ProgressMode::never)
    fmt::print(stderr,
               "bapbench: {}: the machine is busy ({}): {}. Every timed sample records the machine's state; "
               "`bapbench compare` gives no verdict where two runs' states differ. Rerun on an idle machine for "
               "figures to keep.\n",
               a.out.string(), s.why, s.line);
  return s;
}

// Tables 1–3 of every rate. Clips are prepared in batches; each batch's decodes are then timed in rounds
// across its clips.
RatesDone run_rates(const TablesJob& a, TablesPlan& plan, Runner& runner, Progress& progress, const TimeLimit& limit) {
  RatesDone done;
  done.skipped = a.selection.corpus.skipped;
  StudyOptions& so = plan.study;
  for (const auto& r : plan.rates) {
    report::SummaryRun sr;
    sr.folder = r.folder;
    sr.title = r.title;
    so.fps = r.fps;
    constexpr std::size_t kBatch = 8;
    std::vector<PreparedClip> batch;
    auto step = [&](const std::string& clip, const std::string& st) { progress.step(r.folder + " " + clip, st); };
    auto time_batch = [&] {
      measure_decode_rounds(batch, so, runner, a.decode_rounds, step);
      for (auto& p : batch) sr.clips.push_back(std::move(p.study));
      batch.clear();
    };
    for (const auto& spec : a.selection.clips) {
      if (done.failed.count(spec.clip)) continue;
      if (limit.passed()) {
        done.cut_short.push_back(r.folder + " " + spec.clip);
        progress.unit_done();
        continue;
      }
      try {
        batch.push_back(prepare_clip(spec, so, step));
      } catch (const InputError& e) {
        if (!a.keep_going) throw;
        progress.finish();
        print_skipped(e.what());
        done.skipped.push_back({spec.path, e.what()});
        done.failed.insert(spec.clip);
      }
      progress.unit_done();
      if (batch.size() == kBatch) time_batch();
    }
    if (!batch.empty()) time_batch();
    fs::create_directories(a.out / r.folder);
    remove_stale_temporaries(a.out / r.folder);
    report::write_tables(a.out / r.folder, sr.clips);
    done.summary.push_back(std::move(sr));
  }
  progress.finish();
  return done;
}

// The reduced frontier (bench/runner/frontier.h) at the first rate, with its own short timings.
ReducedFrontier run_reduced_frontier(const TablesJob& a, const TablesPlan& plan, RatesDone& done, Progress& progress,
                                     const TimeLimit& limit) {
  ReducedFrontier rf;
  rf.folder = plan.rates.front().folder + "/frontier";
  if (!a.frontier) return rf;
  if (limit.passed()) {
    done.cut_short.push_back(rf.folder + " (the whole reduced frontier)");
    return rf;
  }
  const auto tf = std::chrono::steady_clock::now();
  FrontierOptions fo;
  fo.fps = plan.rates.front().fps;
  fo.reduced = true;
  fo.encode_reps = 2;
  fo.wnic = plan.study.wnic;
  fo.cpu = plan.study.cpu;
  fo.cpu_unavailable = plan.study.cpu_unavailable;
  fo.stop = limit.predicate();
  RunnerOptions fro = plan.meters;
  fro.min_seconds = std::min(a.min_time, 0.01);
  fro.min_reps = 3;
  fro.warmup_min = 1;
  fro.max_seconds = 0.02;
  // Its points are timed briefly; the whole-machine windows (4 × --energy-window per decode) are for
  // Table 2 and `bapbench frontier --meters hwmon,battery`.
  fro.hwmon = fro.battery = false;
  Runner frunner(fro);
  const std::string& folder = rf.folder;
  nlohmann::json meta = {{"command", a.command_line}, {"commit", a.build.commit}, {"fps", fo.fps}, {"reduced", true}};
  std::vector<ClipSpec> fspecs;  // the clips that read (--keep-going skips the others)
  for (const auto& sp : a.selection.clips)
    if (!done.failed.count(sp.clip)) fspecs.push_back(sp);
  rf.run = run_frontier(fspecs, fo, frunner, a.out / folder, meta.dump(),
                        [&](const std::string& clip, const std::string& st) { progress.step(folder + " " + clip, st); });
  progress.finish();
  for (const auto& c : rf.run->skipped_clips) done.cut_short.push_back(folder + " " + c + " (every point)");
  for (const auto& p : rf.run->skipped_points) done.cut_short.push_back(folder + " " + p);
  rf.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
  return rf;
}

// The frontier's section of summary.md, with the pictures drawn so far (none before plotting).
std::string frontier_section(const ReducedFrontier& rf, const RateRun& rate, const std::vector<std::string>& pictures) {
  if (!rf.run) return {};
  std::vector<std::string> pics;
  for (const auto& p : pictures) pics.push_back(rf.folder + "/" + p);
  return report::frontier_markdown(rf.run->points, rf.run->table, pics,
                                   fmt::format("Frontier (reduced grid, {}; `{}/frontier.csv`; {:.1f} s)", rate.title,
                                               rf.folder, rf.seconds));
}

nlohmann::json decode_rounds_record(const std::vector<report::SummaryRun>& summary) {
  nlohmann::json rounds = nlohmann::json::array();
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  for (const auto& sr : summary)
    for (const auto& c : sr.clips)
      for (std::size_t k = 0; k < c.decode_states.size(); ++k) {
        const MachineState& st = c.decode_states[k];
        rounds.push_back({{"folder", sr.folder}, {"clip", c.clip}, {"round", k + 1}, {"seconds", st.seconds},
                          {"steal_pct", opt(st.steal_pct)}, {"load_1min", opt(st.load_1min)},
                          {"running_tasks", opt(st.running_tasks)}, {"cpu_mhz", opt(st.cpu_mhz)},
                          {"why_missing", st.why}});
      }
  return rounds;
}

// machine.json's manifest, less elapsed_s (the caller stamps it last).
report::RunManifest tables_manifest(const TablesJob& a, const TablesPlan& plan, const Runner& runner,
                                    const MeterRecord& meters_used, const StartState& start, const RatesDone& done) {
  report::BuildInfo build = a.build;
  build.openmp_threads = omp_get_max_threads();
  report::RunManifest m = report::machine_manifest(build, a.run_options);
  m.meters = meters_used.json;
  m.models = {{"wnic", report::profile_record(find_energy_profile("wnic", a.wnic))},
              {"cpu", cpu_model_record(plan.cpu_choice)},
              {"bus", report::profile_record(find_energy_profile("bus", a.bus))}};
  m.models["wnic"]["name"] = plan.study.wnic.name;
  m.models["bus"]["name"] = plan.study.bus.name;
  // What the run resolved, beside the command line's options that machine_manifest recorded.
  m.options.update(nlohmann::json{
      {"fps", a.fps}, {"native", a.native}, {"nd_min", a.nd_min}, {"nd_step", a.nd_step},
      {"max_nd_values", a.max_nd_values}, {"closed_loop", a.closed_loop}, {"meters", a.meter_list},
      {"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", plan.meters.max_seconds},
      {"decode_rounds", a.decode_rounds}, {"target_ci_pct", a.target_ci}, {"pin_cpu", a.pin_cpu},
      {"decode_cpu_time_meter", runner.cpu_time_meter()}, {"threads", omp_get_max_threads()},
      {"codecs", a.codecs.empty() ? std::string("all") : fmt::format("{}", fmt::join(a.codecs, ","))},
      {"decoders", plan.study.decoders}});
  record_selection(m, a.selection, done.failed, done.skipped, a.keep_going);
  for (const auto& r : plan.rates) m.folders.push_back(r.folder);
  m.command = a.command_line;
  m.machine_state = machine_state_json(start.first, start.state, &thread_scheduler_events());
  m.machine_state["at_start"]["busy"] = start.busy ? nlohmann::json(start.why) : nlohmann::json(false);
  m.machine_state["decode_rounds"] = decode_rounds_record(done.summary);
  m.time_limit = report::ManifestTimeLimit{a.time_limit, !done.cut_short.empty(), done.cut_short};
  return m;
}

// summary.md: the rates' tables, then shard, skipped files, what the time limit cut, and the frontier.
std::string summary_md(const TablesJob& a, const RatesDone& done, const std::vector<std::string>& meter_lines,
                       const std::string& machine_line, double elapsed, const std::string& plots_note,
                       const StartState& start, const std::string& frontier_md) {
  const Shard& shard = a.selection.shard;
  const std::string state_note =
      start.busy ? fmt::format("**The machine was busy when this run started** ({}): {}. Each sample's state "
                               "is in `samples.csv`; `bapbench compare` gives no verdict where two runs' states "
                               "differ.\n\n",
                               start.why, start.line)
                 : fmt::format("Machine state at the start: {} (not busy).\n\n", start.line);
  std::string md =
      report::summary_markdown(done.summary, meter_lines, a.command_line, machine_line, elapsed, plots_note, state_note);
  if (shard.n > 1)
    md += fmt::format("\n## Shard\n\nShard {} of the {} clips of {} ({} here); `bapbench merge` joins the shards.\n",
                      shard.label(), a.selection.corpus.clips.size(), a.selection.corpus.root.string(),
                      a.selection.clips.size() - done.failed.size());
  if (!done.skipped.empty()) {
    md += "\n## Skipped files (--keep-going)\n\n";
    for (const auto& sk : done.skipped) md += "- `" + sk.error + "`\n";
  }
  if (!done.cut_short.empty()) {
    md += fmt::format("\n## Cut short (--time-limit {:g} s)\n\nThe run passed its time limit and started no new work "
                      "after it; the tables hold the clips measured before. Skipped ({}):\n\n",
                      a.time_limit, done.cut_short.size());
    for (const auto& c : done.cut_short) md += "- " + c + "\n";
  }
  return md + frontier_md;
}

// scripts/plot on each rate folder: the pictures' paths into `summary`; the failure, or empty.
std::string plot_rates(const fs::path& out, std::vector<report::SummaryRun>& summary, const std::string& commit) {
  const std::string plot = resource_path("scripts/plot").string();
  for (auto& sr : summary) {
    std::string clip_map;
    for (const auto& c : sr.clips) clip_map += (clip_map.empty() ? "" : ",") + c.motion + "=" + c.clip;
    SpawnOptions so_plot;
    so_plot.out = SpawnOptions::Stream::to_stderr;
    const SpawnResult pr = spawn({plot, (out / sr.folder).string(), "--commit", commit.substr(0, 12), "--rate", sr.title,
                                  "--clips", clip_map},
                                 so_plot);
    if (!pr.ok())
      return !pr.error.empty() ? pr.error : fmt::format("{} exited with status {} on {}/", plot, pr.exit_code, sr.folder);
    for (const auto& c : sr.clips)
      for (const char* fig : {"fig4", "fig4_level", "fig6", "fig5"}) {
        const std::string f = fig;
        std::string rel = f == "fig4_level" ? sr.folder + "/fig4_" + c.motion + "_level.png"
                                            : sr.folder + "/" + f + "_" + c.motion + ".png";
        if (fs::exists(out / rel)) sr.pictures.push_back(rel);
      }
  }
  return {};
}

void print_outcome(const TablesJob& a, const TablesPlan& plan, const RatesDone& done, const report::RunManifest& m,
                   const std::vector<std::string>& meter_lines, const std::string& plot_failure) {
  const double elapsed = m.elapsed_s.value_or(0);
  if (a.json) {
    nlohmann::json j = {{"out", a.out.string()}, {"folders", m.folders}, {"clips", a.selection.clips.size()},
                        {"busy_at_start", m.machine_state["at_start"]["busy"]},
                        {"elapsed_s", elapsed}, {"git_commit", m.git_commit}, {"meters", meter_lines},
                        {"plots", !a.plots ? nlohmann::json("not requested")
                                           : plot_failure.empty() ? nlohmann::json("drawn")
                                                                  : nlohmann::json("missing: " + plot_failure)},
                        {"cut_short", !done.cut_short.empty()}, {"skipped_by_time_limit", done.cut_short}};
    j["tables"] = table_rows_json(a.out, m.folders);
    fmt::print("{}\n", j.dump(2));
    return;
  }
  const Shard& shard = a.selection.shard;
  fmt::print("wrote {} (", a.out.string());
  for (std::size_t i = 0; i < plan.rates.size(); ++i) fmt::print("{}{}/", i ? ", " : "", plan.rates[i].folder);
  fmt::print(", summary.md, machine.json) for {} clips{} in {:.1f} s\n", a.selection.clips.size() - done.failed.size(),
             shard.n > 1 ? " (shard " + shard.label() + ")" : std::string(), elapsed);
  if (!done.skipped.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in summary.md and machine.json)\n",
               done.skipped.size());
  for (const auto& l : meter_lines) fmt::print("  {}\n", l);
}

}  // namespace

TablesOutcome run_tables_job(const TablesJob& a) {
  const auto t_start = std::chrono::steady_clock::now();
  const TimeLimit limit(a.time_limit);
  const fs::path& out = a.out;
  TablesPlan plan = check_tables_job(a);
  if (a.threads > 0) omp_set_num_threads(a.threads);
  Runner runner(plan.meters);
  // Every option is checked: only now is the folder made.
  fs::create_directories(out);
  remove_stale_temporaries(out);
  const StartState start = read_start_state(a);

  Progress progress(plan.rates.size() * a.selection.clips.size(), a.progress);
  RatesDone done = run_rates(a, plan, runner, progress, limit);
  const ReducedFrontier rf = run_reduced_frontier(a, plan, done, progress, limit);
  std::string frontier_md = frontier_section(rf, plan.rates.front(), {});

  const MeterRecord meters_used = meter_record(runner, plan.meters.counters);
  std::vector<std::string> meter_lines = meters_used.lines;
  std::string loops;
  for (const auto& [codec, path] : plan.study.decoders)
    loops += fmt::format("{}{}: {}", loops.empty() ? "" : ", ", codec, path);
  meter_lines.push_back(fmt::format("Decoder loops: {} (--decoder {})", loops, a.decoder));
  report::RunManifest manifest = tables_manifest(a, plan, runner, meters_used, start, done);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  manifest.elapsed_s = elapsed;
  const nlohmann::json& cpu = manifest.machine["cpu"];
  const std::string machine_line =
      fmt::format("{} ({} logical CPUs), commit {}", cpu.value("model_name", std::string("?")),
                  cpu.value("logical_cpus", 0), a.build.commit.substr(0, 12));
  auto write_summary = [&](const std::string& plots_note) {
    write_file_atomic(out / "summary.md",
                      summary_md(a, done, meter_lines, machine_line, elapsed, plots_note, start, frontier_md));
  };
  // summary.md and machine.json first: a plotting failure never costs the results.
  write_summary(a.plots ? "The pictures are being drawn (scripts/plot); if this line stays, plotting was interrupted." : "");
  report::write_manifest(out, manifest);  // marks the folder complete

  std::string plot_failure;
  if (a.plots) {
    plot_failure = plot_rates(out, done.summary, a.build.commit);
    if (plot_failure.empty() && rf.run) {  // the frontier's pictures, after its CSV and summary.md
      const FrontierPictures fp = plot_frontier(out / rf.folder, rf.run->points, a.build.commit);
      if (!fp.failure.empty()) plot_failure = fp.failure + " on " + rf.folder + "/";
      else frontier_md = frontier_section(rf, plan.rates.front(), fp.pictures);
    }
    if (!plot_failure.empty()) {
      for (auto& sr : done.summary) sr.pictures.clear();
      frontier_md = frontier_section(rf, plan.rates.front(), {});
      write_summary("The pictures are missing: " + plot_failure +
                    " (scripts/plot needs gnuplot; scripts/setup installs gnuplot-nox). Every table and CSV is complete.");
    } else {
      write_summary("");
    }
  }
  print_outcome(a, plan, done, manifest, meter_lines, plot_failure);
  if (!plot_failure.empty())
    throw IoError(out.string(), "plots missing: " + plot_failure + "; summary.md, machine.json and the CSVs are written");
  if (!done.cut_short.empty())
    fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} skipped (listed in summary.md)\n", out.string(),
               a.time_limit, done.cut_short.size());
  return TablesOutcome{!done.cut_short.empty()};
}

}  // namespace bap::bench
