#include "bench/runner/study.h"

#include "bench/runner/codec_list.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <omp.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <any>
#include <set>
#include <stdexcept>

#include <unistd.h>

#include "bench/runner/speed_probe.h"
#include "codecs/codec.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "energy/rapl_package.h"
#include "energy/clock.h"
#include "reports/csv.h"
#include "reports/stats.h"

namespace bap::bench {
namespace fs = std::filesystem;
using report::ClipStudy;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

report::Timing timing_of(std::vector<double> ms, std::vector<double> cpu_ms = {}) {
  stats::Summary s = stats::summarize(ms);
  report::Timing t;
  t.median_ms = s.median;
  t.min_ms = s.min;
  t.reps = ms.size();
  t.wall_ms = std::move(ms);
  t.cpu_ms = std::move(cpu_ms);
  return t;
}

// Times `op` with warm-up and at least min_reps / min_seconds (compression times, Table 3), wall and
// thread CPU time per call.
// The machine's state is read around each call, outside the clocks.
template <class F>
report::Timing time_op(F&& op, int min_reps, double min_seconds) {
  op();  // warm-up
  std::vector<double> ms, cpu;
  std::vector<MachineState> state;
  StateMeter meter;
  double total = 0;
  while (static_cast<int>(ms.size()) < min_reps || total < min_seconds * 1e3) {
    meter.start();
    const std::uint64_t c0 = thread_cpu_now_ns();
    auto t0 = std::chrono::steady_clock::now();
    op();
    ms.push_back(ms_since(t0));
    cpu.push_back(static_cast<double>(thread_cpu_now_ns() - c0) * 1e-6);
    state.push_back(meter.stop());
    state.back().why.clear();
    total += ms.back();
    if (ms.size() >= 10000) break;
  }
  report::Timing t = timing_of(std::move(ms), std::move(cpu));
  t.state = std::move(state);
  return t;
}

// Pools one round's timing into `into` (its samples labelled with the round), and updates the statistics.
void append_timing(report::Timing& into, report::Timing&& round, int round_number) {
  into.wall_ms.insert(into.wall_ms.end(), round.wall_ms.begin(), round.wall_ms.end());
  into.cpu_ms.insert(into.cpu_ms.end(), round.cpu_ms.begin(), round.cpu_ms.end());
  into.rounds.insert(into.rounds.end(), round.wall_ms.size(), round_number);
  into.state.insert(into.state.end(), round.state.begin(), round.state.end());
  stats::Summary s = stats::summarize(into.wall_ms);
  into.median_ms = s.median;
  into.min_ms = s.min;
  into.reps = into.wall_ms.size();
}

std::vector<report::WnicFigure> wnic_figures(const WnicProfile& p, std::size_t bytes, double duration_s) {
  std::vector<report::WnicFigure> out;
  for (const WnicEnergy& w : wnic_energy_all(p, bytes, duration_s)) {
    report::WnicFigure f;
    f.bandwidth_bps = w.bandwidth_bps;
    f.bandwidth_label = format_bandwidth(w.bandwidth_bps);
    f.energy_mJ = w.energy_mJ;
    f.realtime = w.realtime;
    f.source = w.provenance.label();
    out.push_back(std::move(f));
  }
  return out;
}

Stream encode_with(const CodecEntry& entry, const CodecOptions& options, const Motion& m) {
  Stream s;
  s.codec = entry.create(options);
  s.enc = s.codec->encode(m);
  s.decoded.resize(m.frames(), m.dofs());
  s.codec->decode(s.enc.bytes, s.decoded, entry.name + " stream of " + m.source);
  return s;
}

report::StreamFigures figures_of(const Stream& s, const Motion& m, const ForwardKinematics& fk,
                                 const JointPositions& original, const StudyOptions& opt) {
  report::StreamFigures f;
  f.codec = s.codec->name();
  f.params = s.codec->describe();
  f.bytes = s.enc.bytes.size();
  Distortion d = distortion(original, fk.positions(s.decoded), m.skeleton.metres_per_unit);
  f.def = d.def;
  f.def_cm = d.def_cm();
  f.max_error_cm = d.max_cm();
  f.wnic = wnic_figures(opt.wnic, f.bytes, m.duration_s());
  return f;
}

// A meter's samples with the round and machine state each was timed in.
report::SampleSeries series_of(report::SampleSeries s, const OpMeasurement& op) {
  if (op.rounds.size() == s.values.size()) s.rounds = op.rounds;
  if (op.state.size() == s.values.size()) s.state = op.state;
  return s;
}

// What every timed operation reports: its repetitions, meters and samples.
report::DecodeCost timed_cost(const OpMeasurement& op, const std::string& codec_label) {
  report::DecodeCost c;
  c.codec = codec_label;
  c.reps = op.reps;
  c.calls_per_rep = op.calls_per_rep;
  c.warmup_reps = op.warmup_reps;
  c.warmed = op.warmed;
  c.stop = op.stop;
  c.values_per_call = op.values_per_call;
  c.frames_per_call = op.frames_per_call;
  c.cost_per_frame = op.cost_per_frame();
  const report::SampleSeries cost = op.cost();
  c.cost_unit = cost.unit;
  c.cost_meter = cost.meter;
  c.cost_measure = cost.measure;
  c.cycles_per_frame = op.cycles_per_frame();
  c.cycles_running_min = c.cycles_per_frame.value ? c.cycles_per_frame.running_fraction : 0;
  c.instructions_per_frame = op.instructions_per_frame();
  c.cpu_ns_per_frame = op.cpu_ns_per_frame();
  c.ns_per_frame = op.wall_ns_per_frame();
  c.tsc_per_frame = op.tsc_ticks_per_frame();
  for (const report::SampleSeries& x : op.all_samples()) c.samples.push_back(series_of(x, op));
  return c;
}

report::WindowEnergyFigure window_figure(const std::optional<WindowEnergy>& w, const Measurement& per_frame) {
  report::WindowEnergyFigure f;
  f.per_frame_J = per_frame;
  if (!w) return f;
  f.uncertainty_J = w->uncertainty_per_frame_J;
  f.work_power_W = w->work_power_W;
  f.idle_power_W = w->idle_power_W;
  f.spread_per_frame_J = w->spread_per_frame_J;
  f.process_cpu_s_per_frame = w->process_cpu_s_per_frame;
  f.pairs = w->pairs.size();
  f.pairs_used = w->pairs_used;
  if (!w->pairs.empty()) f.window_s = w->pairs.front().work_s;
  return f;
}

report::DecodeCost decode_cost(const OpMeasurement& op, const std::string& codec_label, const Stream& s,
                               const Motion& m, const StudyOptions& opt) {
  report::DecodeCost c = timed_cost(op, codec_label);
  c.hwmon_energy = window_figure(op.hwmon_energy, op.hwmon_energy_per_frame_J());
  c.battery_energy = window_figure(op.battery_energy, op.battery_energy_per_frame_J());
  if (op.energy) c.warnings = op.energy->warnings, c.energy_domains = package_energy(*op.energy).domains;
  Measurement rapl = op.rapl_energy_per_frame_J();
  if (rapl.value) {
    c.energy_per_frame_J = rapl;
  } else if (!opt.cpu) {
    c.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J",
                                                    opt.cpu_unavailable + "; RAPL " + rapl.provenance.detail);
  } else {
    // No RAPL: model it from cycles (perf core cycles, else TSC reference ticks), and say so.
    const bool core = c.cycles_per_frame.value.has_value();
    const Measurement& cyc = core ? c.cycles_per_frame : c.tsc_per_frame;
    if (cyc.value)
      c.energy_per_frame_J = cpu_energy(*opt.cpu, cyc.value, core ? CycleKind::core : CycleKind::tsc_reference,
                                        cyc.provenance.label() + "; RAPL " + rapl.provenance.detail, "energy_per_frame");
    else
      c.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J",
                                                      "no cycle count to model from; RAPL " + rapl.provenance.detail);
  }
  // The bus model counts what the counting decoder says this decode reads and writes.
  MotionMatrix scratch(s.decoded.rows(), s.decoded.cols());
  const TrafficCounter& count = find_codec(s.codec->name()).count_traffic;
  std::optional<DecodeTraffic> t;
  if (count) t = count(s.enc.bytes, scratch, codec_label);
  if (t) {
    BusEnergy bus = bus_energy(bus_bytes(s.enc.bytes.size(), *t, static_cast<std::uint64_t>(m.frames() * m.dofs())),
                               opt.bus);
    c.bus = bus.measurements();
    c.traffic_source = Provenance::measured(t->method).label();
    c.traffic = std::move(t);
  } else {
    c.traffic_source = Provenance::unavailable("no counting decoder for codec " + s.codec->name()).label();
    const std::string why = "bus model: no counting decoder for codec " + s.codec->name();
    for (const char* n : {"bus_mw_energy", "bus_cm_energy", "bus_mg_energy", "bus_energy"})
      c.bus.push_back(Measurement::unavailable(n, "mJ", why));
  }
  return c;
}

// The speed probe's figures are per pass: its samples are named probe_*_per_pass.
report::DecodeCost probe_cost(const OpMeasurement& op) {
  report::DecodeCost c = timed_cost(op, op.label);
  for (report::SampleSeries& series : c.samples) series.measure = report::speed_probe_measure(series.measure);
  c.cost_measure = report::speed_probe_measure(c.cost_measure);
  return c;
}

report::DecodeCost not_decoded(const std::string& codec, const std::string& why) {
  report::DecodeCost c;
  c.codec = codec;
  c.cost_per_frame = Measurement::unavailable("decode_cost_per_frame", "ns", why);
  c.cycles_per_frame = Measurement::unavailable("decode_cycles_per_frame", "cycles", why);
  c.instructions_per_frame = Measurement::unavailable("decode_instructions_per_frame", "instructions", why);
  c.cpu_ns_per_frame = Measurement::unavailable("decode_cpu_ns_per_frame", "ns", why);
  c.ns_per_frame = Measurement::unavailable("decode_wall_ns_per_frame", "ns", why);
  c.tsc_per_frame = Measurement::unavailable("decode_tsc_ticks_per_frame", "ticks", why);
  c.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J", why);
  c.hwmon_energy.per_frame_J = c.battery_energy.per_frame_J = Measurement::unavailable("energy_per_frame", "J", why);
  c.traffic_source = Provenance::unavailable(why).label();
  return c;
}

}  // namespace

std::map<std::string, std::string> study_decoders(const std::string& requested) {
  std::map<std::string, std::string> out;
  std::string known;
  for (const auto& e : codec_registry()) {
    if (!e.decoder_choice) continue;
    const auto& paths = e.decoder_choice.paths;
    for (const auto& p : paths)
      if (known.find(p) == std::string::npos) known += (known.empty() ? "" : ", ") + p;
    if (requested == "auto" || std::find(paths.begin(), paths.end(), requested) != paths.end())
      out[e.name] = e.decoder_choice.resolve(requested);  // UsageError when this CPU lacks it
  }
  if (out.empty()) throw UsageError(fmt::format("--decoder: '{}' is no codec's decoder path (allowed: auto, {})", requested, known));
  return out;
}

std::vector<StudyRowOf> study_rows(const StudyParams& params) {
  std::vector<StudyRowOf> rows;
  for (const auto& e : codec_registry())
    for (const auto& r : e.study_rows)
      if (params.closed_loop || !r.closed_loop) rows.push_back({&e, &r});
  const auto budgets = std::count_if(rows.begin(), rows.end(), [](const StudyRowOf& r) { return r.row->budget; });
  if (budgets != 1) throw std::logic_error(fmt::format("the study has {} budget rows, not one", budgets));
  std::stable_partition(rows.begin(), rows.end(), [](const StudyRowOf& r) { return r.row->budget; });
  return rows;
}

namespace {

// What the study decodes, from the registry's study rows: each Table 2 row's label and its codec's name.
std::vector<std::string> study_decodes(std::vector<std::string>* labels_only) {
  std::vector<std::string> names;
  for (const auto& [entry, row] : study_rows({})) {
    if (!row->table2) continue;
    for (const std::string& n : {entry->name, row->label})
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    if (row->label != entry->name) labels_only->push_back(row->label);
  }
  return names;
}

// `NAME:OPTION=V,W:...`: one Table 2 row per combination of the given values, the codec's defaults
// otherwise, labelled "NAME@OPTION=V@..." (each value already checked against the codec's specs).
std::vector<StudyOptions::FixedRow> fixed_rows(const CodecChoice& c) {
  std::vector<CodecOptions> combos{CodecOptions{}};
  for (const auto& setting : c.settings) {
    std::vector<CodecOptions> next;
    for (const auto& base : combos)
      for (const auto& v : setting.second) {
        CodecOptions o = base;
        o[setting.first] = v;
        next.push_back(std::move(o));
      }
    combos = std::move(next);
  }
  std::vector<StudyOptions::FixedRow> rows;
  for (const auto& o : combos) {
    std::string label = c.name;
    for (const auto& setting : c.settings) label += "@" + setting.first + "=" + o.at(setting.first);
    StudyRow row;
    row.label = label;
    row.title = label;
    row.table2 = true;
    row.choose = fixed_options(o);
    rows.push_back({c.entry, std::move(row)});
  }
  return rows;
}

}  // namespace

StudyCodecs select_study_codecs(const std::string& text, const std::string& command) {
  StudyCodecs out;
  std::vector<std::string> labels;
  const std::vector<std::string> decodes = study_decodes(&labels);
  for (const auto& c : parse_codec_list(text, "--codecs", labels)) {
    if (!c.settings.empty()) {  // parse_codec_list refused settings on a stream label
      for (auto& row : fixed_rows(c)) {
        out.codecs.push_back(row.row.label);
        out.fixed_rows.push_back(std::move(row));
      }
      continue;
    }
    if (std::find(decodes.begin(), decodes.end(), c.name) == decodes.end())
      throw UsageError(fmt::format("--codecs: {} decodes no {} stream (it times: {}); `bapbench frontier --codecs {}` "
                                   "measures it",
                                   command, c.name, fmt::join(decodes, ", "), c.name));
    out.codecs.push_back(c.name);
  }
  return out;
}

namespace {

// Table 3's timed search: `search_reps` times on one thread and on all, interleaved; the last result kept.
std::any timed_search(const StudyRow& row, const StudyContext& ctx, const StudyOptions& opt,
                      report::StudyStream& out) {
  std::any result;
  std::vector<double> ms, ms_single;
  std::vector<MachineState> state, state_single;  // the switches: of this (the calling) thread
  StateMeter state_meter;
  const int all_threads = omp_get_max_threads();
  for (int rep = 0; rep < std::max(1, opt.search_reps); ++rep) {
    for (const bool single : {true, false}) {
      omp_set_num_threads(single ? 1 : all_threads);
      state_meter.start();
      const auto t0 = std::chrono::steady_clock::now();
      result = row.search(ctx);
      (single ? ms_single : ms).push_back(ms_since(t0));
      (single ? state_single : state).push_back(state_meter.stop());
      (single ? state_single : state).back().why.clear();
    }
  }
  omp_set_num_threads(all_threads);
  out.search = timing_of(std::move(ms));
  out.search.state = std::move(state);
  out.search.threads = all_threads;
  out.search_single = timing_of(std::move(ms_single));
  out.search_single.state = std::move(state_single);
  out.search_single.threads = 1;
  return result;
}

CodecOptions with_decoder(CodecOptions o, const CodecEntry& entry, const StudyOptions& opt) {
  if (const auto it = opt.decoders.find(entry.name); it != opt.decoders.end()) o.emplace("decoder", it->second);
  return o;
}

}  // namespace

PreparedClip prepare_clip(const ClipSpec& spec, const StudyOptions& opt, const ProgressFn& progress) {
  auto stage = [&](const std::string& s) {
    if (progress) progress(spec.clip, s);
  };
  stage("read");
  Motion m = read_clip(spec);
  const double source_fps = m.fps;  // a BVH's own rate
  if (opt.fps > 0 && opt.fps < m.fps) m = resample(m, opt.fps);

  ClipStudy c;
  c.motion = spec.motion;
  c.clip = spec.clip;
  c.source = spec.file.filename().string();
  c.asf = spec.asf.empty() ? std::string() : spec.asf.filename().string();
  c.frames = static_cast<std::size_t>(m.frames());
  c.dofs = static_cast<std::size_t>(m.dofs());
  c.fps = m.fps;
  c.source_fps = source_fps;
  c.duration_s = m.duration_s();
  c.raw_bytes = 4 * c.frames * c.dofs;  // float32 values: the 4mn of eq. 6
  c.metres_per_unit = m.skeleton.metres_per_unit;

  ForwardKinematics fk(m.skeleton);
  const JointPositions original = fk.positions(m.X);
  StudyContext ctx{m, opt.params};
  auto d = std::make_unique<ClipDecodes>();
  d->clip = spec.clip;
  std::vector<StudyRowOf> rows = study_rows(opt.params);
  for (const auto& f : opt.fixed_rows) rows.push_back({f.entry, &f.row});
  for (const auto& [entry, row] : rows) {
    stage(row->label);
    StudyContext rc = ctx;
    rc.file_bytes = [entry = entry](const Motion& x, const CodecOptions& o) { return entry->create(o)->encode(x).bytes.size(); };
    report::StudyStream s;
    s.label = row->label;
    s.title = row->title;
    s.table1 = row->table1, s.table2 = row->table2, s.budget = row->budget, s.reference = row->reference;
    s.fits_budget = row->fits_budget;
    s.def_cm_precision = row->def_cm_precision;
    s.encode_timing = row->encode_timing;
    s.search_timing = row->search ? row->search_timing : std::string();
    const std::any searched = row->search ? timed_search(*row, rc, opt, s) : std::any();
    StudyChoice choice = row->choose(rc, searched);
    std::optional<Motion> input;
    if (choice.input) input = choice.input(m);
    const CodecOptions options = with_decoder(choice.options, *entry, opt);
    Stream st = encode_with(*entry, options, input ? *input : m);
    s.stream = figures_of(st, m, fk, original, opt);
    s.settings = std::move(choice.settings);
    s.feasible = choice.feasible && s.stream.bytes <= c.budget_bytes;  // the real file fits
    c.table2_cells.insert(c.table2_cells.end(), choice.clip_cells.begin(), choice.clip_cells.end());
    c.table3_cells.insert(c.table3_cells.end(), choice.table3_cells.begin(), choice.table3_cells.end());
    c.figures.insert(c.figures.end(), choice.figures.begin(), choice.figures.end());
    c.notes.insert(c.notes.end(), choice.notes.begin(), choice.notes.end());
    if (row->budget) {
      // Table 2: the budget is this row's file, byte for byte (eq. 6 with f = S / 4mn).
      c.budget_bytes = s.stream.bytes;
      c.f = static_cast<double>(c.budget_bytes) / static_cast<double>(c.raw_bytes);
      ctx.budget_label = row->label;
      ctx.budget_bytes = c.budget_bytes;
      ctx.budget_fraction = c.f;
      ctx.budget_def = s.stream.def, ctx.budget_def_cm = s.stream.def_cm;
      ctx.budget_max_error_cm = s.stream.max_error_cm;
    }
    const std::size_t index = c.streams.size();
    if (!row->encode_timing.empty()) d->encoders.push_back({index, entry->create(options), std::move(input)});
    if (row->table2) {
      // --codecs: rows left out are not timed; their cost cells say so.
      if (opt.measures(row->label, entry->name)) d->entries.push_back({row->label, std::move(st), index});
      else s.decode = not_decoded(row->label, "not selected (--codecs)");
    }
    c.streams.push_back(std::move(s));
  }
  d->motion = std::move(m);
  return {std::move(c), std::move(d)};
}

void measure_decode_rounds(std::vector<PreparedClip>& clips, const StudyOptions& opt, Runner& runner, int rounds,
                           const ProgressFn& progress) {
  rounds = std::max(1, rounds);
  const RunnerOptions& ro = runner.options();
  // Each round takes its share of the repetitions and time; RAPL, which needs 0.2 s of repeated work per
  // decode, is read in the first round only.
  RoundOptions round;
  round.min_reps = std::max(2, (ro.min_reps + rounds - 1) / rounds);
  round.min_seconds = ro.min_seconds / rounds;
  round.max_seconds = ro.max_seconds / rounds;
  // Every round decodes from its own copy of each stream, at its own offset from a page boundary, into
  // its own output: where the data lies (cache sets, 4 KiB aliasing between input and output) moves a
  // decode's cost by percents from one process to the next, and pooled rounds average over it.
  struct RoundJobs {
    std::vector<std::vector<std::byte>> inputs;
    std::vector<MotionMatrix> outs;
    std::vector<DecodeJob> jobs;
  };
  std::vector<std::vector<OpMeasurement>> acc(clips.size());  // per clip: the decodes, then the speed probe
  for (int r = 0; r < rounds; ++r) {
    round.energy = r == 0;
    for (std::size_t i = 0; i < clips.size(); ++i) {
      ClipStudy& c = clips[i].study;
      ClipDecodes& d = *clips[i].decodes;
      RoundJobs rj;
      rj.inputs.reserve(d.entries.size());
      rj.outs.reserve(d.entries.size());
      const auto offset = static_cast<std::size_t>(r) * 1088 % 4096;  // a multiple of 64, new each round
      for (const auto& e : d.entries) {
        const std::span<const std::byte> bytes = e.stream.enc.bytes;
        rj.inputs.emplace_back(bytes.size() + 4096);
        std::byte* base = rj.inputs.back().data();
        std::byte* at = base + ((4096 - reinterpret_cast<std::uintptr_t>(base) % 4096) % 4096 + offset) % 4096;
        std::copy(bytes.begin(), bytes.end(), at);
        rj.outs.emplace_back(d.motion.frames(), d.motion.dofs());
        rj.jobs.push_back({d.clip + " " + e.label, e.stream.codec.get(), std::span<const std::byte>(at, bytes.size()),
                           &e.stream.decoded, &rj.outs.back()});
      }
      if (progress) progress(c.clip, rounds > 1 ? fmt::format("decode cost, round {}/{}", r + 1, rounds) : "decode cost");
      GroupMeasurement g = measure_decodes(runner, rj.jobs, {speed_probe()}, round);
      // Table 3: at least 3 encodes and 0.02 s each, shared by the rounds.
      const int encode_reps = std::max(1, (3 + rounds - 1) / rounds);
      for (const auto& e : d.encoders) {
        const Motion& input = e.input ? *e.input : d.motion;
        append_timing(c.streams[e.row].encode, time_op([&] { (void)e.codec->encode(input); }, encode_reps, 0.02 / rounds),
                      r + 1);
      }
      if (r == 0) {
        acc[i] = std::move(g.ops);
        c.decode_cpu = g.cpu;
        c.decode_pinning = g.pinning;
        c.load_before = g.load_before;
        c.decode_seconds = 0;
        c.decode_states.clear();
      } else {
        for (std::size_t k = 0; k < g.ops.size(); ++k) append_round(acc[i][k], std::move(g.ops[k]));
        if (g.cpu != c.decode_cpu) c.decode_pinning += fmt::format("; round {} pinned to CPU {}", r + 1, g.cpu);
      }
      c.load_after = g.load_after;
      c.decode_states.push_back(g.state);
      c.decode_seconds += g.seconds;
    }
  }
  for (std::size_t i = 0; i < clips.size(); ++i) {
    ClipStudy& c = clips[i].study;
    ClipDecodes& d = *clips[i].decodes;
    for (std::size_t k = 0; k < d.entries.size(); ++k)
      c.streams[d.entries[k].row].decode =
          decode_cost(acc[i][k], d.entries[k].label, d.entries[k].stream, d.motion, opt);
    c.speed_probe = probe_cost(acc[i].back());
    c.decode_rounds = rounds;
    c.online_cpus = static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  }
}

ClipStudy study_clip(const ClipSpec& spec, const StudyOptions& opt, Runner& runner, const ProgressFn& progress,
                     int rounds) {
  std::vector<PreparedClip> one;
  one.push_back(prepare_clip(spec, opt, progress));
  measure_decode_rounds(one, opt, runner, rounds, progress);
  return std::move(one.front().study);
}

}  // namespace bap::bench
