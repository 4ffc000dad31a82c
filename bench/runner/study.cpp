#include "bench/runner/study.h"

#include <fmt/format.h>

#include <omp.h>

#include <chrono>
#include <cmath>
#include <set>

#include <unistd.h>

#include "bench/runner/speed_probe.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/qcp_search.h"
#include "codecs/codec.h"
#include "base/error.h"
#include "codecs/motion/euler.h"
#include "codecs/motion/io.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "bench/runner/equal_size.h"
#include "energy/rapl_package.h"
#include "energy/clock.h"
#include "reports/csv.h"
#include "reports/stats.h"

namespace bap::bench {
namespace fs = std::filesystem;
using report::ClipStudy;

int auto_nd_step(std::size_t n, int nd_min, int max_nd_values) {
  const long long span = static_cast<long long>(n) - nd_min;  // nd runs nd_min..n
  if (span <= 0 || max_nd_values <= 1) return 1;
  return static_cast<int>(std::max<long long>(1, (span + max_nd_values - 2) / (max_nd_values - 1)));
}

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

Stream encode_with(const std::string& codec_name, const CodecOptions& options, const Motion& m) {
  Stream s;
  s.codec = find_codec(codec_name).create(options);
  s.enc = s.codec->encode(m);
  s.decoded.resize(m.frames(), m.dofs());
  s.codec->decode(s.enc.bytes, s.decoded, codec_name + " stream of " + m.source);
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

CodecOptions bai_options(int fdf, int bits, int nd, bool packed, bool closed_loop, const std::string& decoder) {
  CodecOptions o{{"fdf", std::to_string(fdf)}, {"bits", std::to_string(bits)}, {"nd", std::to_string(nd)},
                 {"decoder", decoder}};
  // emplace, not operator[] = "1": GCC 12 -O3 raises a false -Wrestrict on the latter here
  if (packed) o.emplace("pack", "1");
  if (closed_loop) o.emplace("closed-loop", "1");
  return o;
}

report::QcpChoice choice_of(const bapindex::SearchResult& r, const report::StreamFigures& real, std::size_t budget) {
  report::QcpChoice q;
  q.searched = true;
  q.feasible = r.feasible && bapindex::fits(real.bytes, budget);
  q.fdf = r.best.fdf;
  q.nd = r.best.nd;
  q.bits = r.best.bits;
  q.packed = r.best.packed;
  q.bytes = real.bytes;
  q.def = real.def;
  q.def_cm = real.def_cm;
  q.max_error_cm = real.max_error_cm;
  q.grid_points = r.grid.size();
  return q;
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
  c.raw_bytes = bapindex::raw_bytes(c.frames, c.dofs);
  c.metres_per_unit = m.skeleton.metres_per_unit;

  ForwardKinematics fk(m.skeleton);
  const JointPositions original = fk.positions(m.X);

  stage("mpeg4");
  Stream mp = encode_with("mpeg4", {}, m);
  c.mpeg4 = figures_of(mp, m, fk, original, opt);
  Stream mf = encode_with("mpeg4-fast", {}, m);
  c.mpeg4_fast = figures_of(mf, m, fk, original, opt);

  stage("bapindex minimum size");
  const int whole = static_cast<int>(c.frames) - 1;  // nd = n − 1: all of d in one segment
  Stream b0 = encode_with("bapindex", bai_options(0, 8, whole, false, false, opt.bapindex_decoder), m);
  Stream b6 = encode_with("bapindex", bai_options(6, 8, whole, false, false, opt.bapindex_decoder), m);
  c.bai_fdf0 = figures_of(b0, m, fk, original, opt);
  c.bai_fdf6 = figures_of(b6, m, fk, original, opt);

  // Table 2: the budget is MPEG-4's file, byte for byte (eq. 6 with f = S_mpeg4 / 4mn), and what must
  // fit is BAP-Indexing's whole file, T + the fixed overhead.
  c.f = static_cast<double>(c.mpeg4.bytes) / static_cast<double>(c.raw_bytes);
  c.budget_bytes = c.mpeg4.bytes;
  const int nd_min = std::min<int>(opt.nd_min, std::max(1, whole));
  c.nd_step = opt.nd_step > 0 ? opt.nd_step : auto_nd_step(c.frames, nd_min, opt.max_nd_values);

  bapindex::SearchOptions so;
  so.budget_bytes = c.budget_bytes;  // the search's own rule (bapindex::fits): the whole file fits
  so.bits = {8};
  so.packs = {false};
  so.nd_min = nd_min;
  so.nd_step = c.nd_step;

  stage("QCP search b=8");
  // Table 3 times the search on one thread and on all of them, interleaved.
  bapindex::SearchResult r8;
  std::vector<double> search_ms, search_ms_single;
  std::vector<MachineState> search_state, search_state_single;  // the switches: of this (the calling) thread
  StateMeter state_meter;
  const int all_threads = omp_get_max_threads();
  for (int rep = 0; rep < std::max(1, opt.search_reps); ++rep) {
    omp_set_num_threads(1);
    state_meter.start();
    auto t0 = std::chrono::steady_clock::now();
    r8 = bapindex::qcp_search(m, so);
    search_ms_single.push_back(ms_since(t0));
    search_state_single.push_back(state_meter.stop());
    omp_set_num_threads(all_threads);
    state_meter.start();
    t0 = std::chrono::steady_clock::now();
    r8 = bapindex::qcp_search(m, so);
    search_ms.push_back(ms_since(t0));
    search_state.push_back(state_meter.stop());
  }
  for (auto* v : {&search_state, &search_state_single})
    for (MachineState& x : *v) x.why.clear();
  c.qcp_search = timing_of(search_ms);
  c.qcp_search.state = std::move(search_state);
  c.qcp_search.threads = all_threads;
  c.qcp_search_single = timing_of(search_ms_single);
  c.qcp_search_single.state = std::move(search_state_single);
  c.qcp_search_single.threads = 1;
  auto cells_of = [](const bapindex::SearchResult& r, std::vector<report::GridCell>& out) {
    for (const auto& g : r.grid) {
      report::GridCell cell;
      cell.fdf = g.fdf;
      cell.nd = g.nd;
      cell.bits = g.bits;
      cell.packed = g.packed;
      cell.size_bytes = g.size_bytes;
      cell.file_bytes = g.file_bytes;
      cell.def = g.def;
      cell.max_error = g.max_error;
      cell.feasible = g.feasible;  // against the search's budget, MPEG-4's file bytes
      out.push_back(cell);
    }
  };
  {
    stage("QCP search b=8 fdf-order=level");
    bapindex::SearchOptions sl = so;
    sl.base.fdf_order = bapindex::FdfOrder::level;
    cells_of(bapindex::qcp_search(m, sl), c.grid8_level);
  }
  cells_of(r8, c.grid8);
  std::vector<double> fs = opt.curve_f;
  if (fs.empty())
    for (int k = 2; k <= 60; ++k) fs.push_back(k / 100.0);
  // Fig. 5: each f allows ⌊f·4mn⌋ file bytes; MPEG-4's own point allows its exact file size.
  std::vector<std::size_t> budgets;
  for (double f : fs) budgets.push_back(bapindex::budget_of_fraction(f, c.frames, c.dofs));
  fs.push_back(c.f);
  budgets.push_back(c.budget_bytes);
  const auto curve = bapindex::def_t_curve(r8, budgets);
  for (std::size_t k = 0; k < curve.size(); ++k) {
    const auto& p = curve[k];
    report::CurveCell cc;
    cc.f = fs[k];
    cc.budget_bytes = budgets[k];
    cc.mpeg4_point = k + 1 == curve.size();
    cc.fdf = p.point.fdf;
    cc.nd = p.point.nd;
    cc.file_bytes = p.point.file_bytes;
    cc.feasible = p.feasible;
    cc.def = p.point.def;
    c.curve.push_back(cc);
  }
  const CodecOptions bai8_options = bai_options(r8.best.fdf, 8, r8.best.nd, false, false, opt.bapindex_decoder);
  Stream s8 = encode_with("bapindex", bai8_options, m);
  c.bai8_stream = figures_of(s8, m, fk, original, opt);
  c.bai8 = choice_of(r8, c.bai8_stream, c.budget_bytes);

  stage("QCP search packed b=4..8");
  bapindex::SearchOptions sp = so;
  sp.bits = opt.packed_bits;
  sp.packs = {true};
  bapindex::SearchResult rp = bapindex::qcp_search(m, sp);
  Stream spk = encode_with("bapindex", bai_options(rp.best.fdf, rp.best.bits, rp.best.nd, true, false, opt.bapindex_decoder), m);
  c.bai_packed_stream = figures_of(spk, m, fk, original, opt);
  c.bai_packed = choice_of(rp, c.bai_packed_stream, c.budget_bytes);

  std::optional<Stream> scl;
  if (opt.closed_loop) {
    stage("QCP search b=8 closed-loop");
    bapindex::SearchOptions sc = so;
    sc.base.closed_loop = true;
    // Same poses, continuous Euler triples: no 180° flips for the closed loop to chase.
    const Motion mc = opt.euler_continuity ? euler_continuous(m) : m;
    bapindex::SearchResult rc = bapindex::qcp_search(mc, sc);
    scl = encode_with("bapindex", bai_options(rc.best.fdf, 8, rc.best.nd, false, true, opt.bapindex_decoder), mc);
    c.bai_closed_stream = figures_of(*scl, m, fk, original, opt);
    c.bai_closed = choice_of(rc, c.bai_closed_stream, c.budget_bytes);
    const auto closed = bapindex::def_t_curve(rc, budgets);  // Fig. 5's closed-loop curve, same budgets
    for (std::size_t k = 0; k < closed.size(); ++k) {
      report::CurveCell cc;
      cc.f = fs[k];
      cc.budget_bytes = budgets[k];
      cc.mpeg4_point = k + 1 == closed.size();
      cc.fdf = closed[k].point.fdf;
      cc.nd = closed[k].point.nd;
      cc.file_bytes = closed[k].point.file_bytes;
      cc.feasible = closed[k].feasible;
      cc.def = closed[k].point.def;
      c.curve_closed.push_back(cc);
    }
  }

  // The error-bounded codecs: each one's bound bisected from MPEG-4's own max error to the largest
  // file that fits (bench/runner/equal_size.h), then encoded at it.
  auto at_mpeg4_size = [&](const std::string& codec, report::BoundChoice& b) {
    stage(codec + " at MPEG-4's size");
    const EqualSizeBound eq = equal_size_bound(codec, m, c.budget_bytes, c.mpeg4.max_error_cm);
    Stream s = encode_with(codec, {{"max-error", eq.option}}, m);
    b.feasible = eq.feasible;
    b.bound_cm = eq.bound_cm;
    b.tighter_cm = eq.tighter_cm;
    b.tighter_bytes = eq.tighter_bytes;
    b.encodes = eq.encodes;
    b.stream = figures_of(s, m, fk, original, opt);
    return s;
  };
  Stream sbr = at_mpeg4_size("bounded-rans", c.bounded);
  Stream sbp = at_mpeg4_size("bounded-pack", c.bounded_pack);

  // The decodes are timed later, in rounds over a batch of clips (measure_decode_rounds).
  auto d = std::make_unique<ClipDecodes>();
  d->clip = spec.clip;
  // Table 3's encode times are taken in the rounds too: fresh codecs with the timed streams' options.
  d->mpeg4_encoder = find_codec("mpeg4").create({});
  d->bai8_encoder = find_codec("bapindex").create(bai8_options);
  auto add = [&](const char* label, Stream&& stream, report::DecodeCost ClipStudy::*cost) {
    // --codecs: streams left out are not timed; their cost cells say so.
    const std::string l = label, codec = l.rfind("bai", 0) == 0 ? "bapindex" : l;
    if (opt.measures(l, codec)) d->entries.push_back({l, std::move(stream), cost});
    else c.*cost = not_decoded(l, "not selected (--codecs)");
  };
  add("mpeg4", std::move(mp), &ClipStudy::mpeg4_decode);
  add("mpeg4-fast", std::move(mf), &ClipStudy::mpeg4_fast_decode);
  add("bai8", std::move(s8), &ClipStudy::bai8_decode);
  add("bai_packed", std::move(spk), &ClipStudy::bai_packed_decode);
  add("bounded-rans", std::move(sbr), &ClipStudy::bounded_decode);
  add("bounded-pack", std::move(sbp), &ClipStudy::bounded_pack_decode);
  if (scl) add("bai_closed", std::move(*scl), &ClipStudy::bai_closed_decode);
  else c.bai_closed_decode = not_decoded("bai_closed", "closed-loop search not run (--no-closed-loop)");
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
      append_timing(c.mpeg4_encode, time_op([&] { (void)d.mpeg4_encoder->encode(d.motion); }, encode_reps, 0.02 / rounds), r + 1);
      append_timing(c.bai_encode, time_op([&] { (void)d.bai8_encoder->encode(d.motion); }, encode_reps, 0.02 / rounds), r + 1);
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
      c.*d.entries[k].cost = decode_cost(acc[i][k], d.entries[k].label, d.entries[k].stream, d.motion, opt);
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
