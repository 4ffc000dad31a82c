#include "bench/runner/study.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <set>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/qcp_search.h"
#include "codecs/codec.h"
#include "codecs/common/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "reports/csv.h"

namespace bap::bench {
namespace fs = std::filesystem;
using report::ClipStudy;

std::vector<ClipSpec> read_clip_manifest(const fs::path& dir) {
  std::vector<ClipSpec> out;
  const fs::path manifest = dir / "clips.csv";
  if (fs::exists(manifest)) {
    report::CsvTable t = report::read_csv(manifest);
    std::set<std::string> motions;
    for (std::size_t r = 0; r < t.rows().size(); ++r) {
      ClipSpec s;
      s.clip = t.at(r, "clip");
      s.motion = t.at(r, "motion");
      s.file = dir / t.at(r, "file");
      s.asf = dir / t.at(r, "asf");
      double fps = 0;
      try {
        fps = std::stod(t.at(r, "source_fps"));
      } catch (const std::exception&) {
        fps = 0;
      }
      if (!(fps > 0)) throw InputError::at_line(manifest.string(), r + 2, "source_fps must be a positive number");
      s.source_fps = fps;
      if (!motions.insert(s.motion).second)
        throw InputError::at_line(manifest.string(), r + 2, "motion '" + s.motion + "' listed twice (one clip per motion)");
      out.push_back(std::move(s));
    }
    return out;
  }
  std::vector<fs::path> amcs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".amc") amcs.push_back(e.path());
  std::sort(amcs.begin(), amcs.end());
  for (const auto& p : amcs) {
    ClipSpec s;
    s.clip = s.motion = p.stem().string();
    s.file = p;
    s.asf = find_asf_for(p);
    out.push_back(std::move(s));
  }
  if (out.empty()) throw UsageError("no clips.csv and no .amc files in " + dir.string());
  return out;
}

int auto_nd_step(std::size_t n, int nd_min, int max_nd_values) {
  const long long span = static_cast<long long>(n) - nd_min;  // nd runs nd_min..n
  if (span <= 0 || max_nd_values <= 1) return 1;
  return static_cast<int>(std::max<long long>(1, (span + max_nd_values - 2) / (max_nd_values - 1)));
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

report::Timing timing_of(std::vector<double> ms) {
  Stat s = Stat::of(ms);
  report::Timing t;
  t.median_ms = s.median;
  t.min_ms = s.min;
  t.reps = ms.size();
  return t;
}

// Times `op` with warm-up and at least min_reps / min_seconds (compression times, Table 3).
template <class F>
report::Timing time_op(F&& op, int min_reps, double min_seconds) {
  op();  // warm-up
  std::vector<double> ms;
  double total = 0;
  while (static_cast<int>(ms.size()) < min_reps || total < min_seconds * 1e3) {
    auto t0 = std::chrono::steady_clock::now();
    op();
    ms.push_back(ms_since(t0));
    total += ms.back();
    if (ms.size() >= 10000) break;
  }
  return timing_of(ms);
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

struct Stream {
  std::unique_ptr<Codec> codec;
  Encoded enc;
  MotionMatrix decoded;
};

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

CodecOptions bai_options(int fdf, int bits, int nd, bool packed, bool closed_loop) {
  CodecOptions o{{"fdf", std::to_string(fdf)}, {"bits", std::to_string(bits)}, {"nd", std::to_string(nd)}};
  if (packed) o["pack"] = "1";
  if (closed_loop) o["closed-loop"] = "1";
  return o;
}

report::QcpChoice choice_of(const bapindex::SearchResult& r, const report::StreamFigures& real) {
  report::QcpChoice q;
  q.searched = true;
  q.feasible = r.feasible;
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

report::DecodeCost decode_cost(Runner& runner, const std::string& label, const Stream& s, const Motion& m,
                               const StudyOptions& opt) {
  MotionMatrix out(m.frames(), m.dofs());
  OpMeasurement op = measure_decode(runner, label, *s.codec, s.enc.bytes, s.decoded, out);
  report::DecodeCost c;
  c.reps = op.reps;
  c.ns_per_call_median = op.wall_ns.median;
  c.ns_per_call_min = op.wall_ns.min;
  c.ns_per_call_max = op.wall_ns.max;
  c.values_per_call = op.values_per_call;
  c.cycles_per_frame = op.cycles_per_frame();
  c.instructions_per_frame = op.instructions_per_frame();
  c.ns_per_frame = op.wall_ns_per_frame();
  Measurement rapl = op.rapl_energy_per_frame_J();
  if (rapl.value) {
    c.energy_per_frame_J = rapl;
  } else {
    // No RAPL: model it from the cycles, and say so.
    const bool core = c.cycles_per_frame.provenance.detail.rfind("perf:", 0) == 0;
    c.energy_per_frame_J = cpu_energy(opt.cpu, c.cycles_per_frame.value, core ? CycleKind::core : CycleKind::tsc_reference,
                                      c.cycles_per_frame.provenance.label() + "; RAPL " + rapl.provenance.detail,
                                      "energy_per_frame");
  }
  DecoderTraffic traffic;
  traffic.stream_bytes_read = s.enc.bytes.size();
  traffic.table_bytes_read = s.codec->decode_working_bytes(s.enc.bytes);
  traffic.other_bytes_read = static_cast<std::uint64_t>(m.dofs()) * 4;  // the previous row, kept in cache
  traffic.bytes_written = static_cast<std::uint64_t>(m.frames() * m.dofs()) * 4;
  BusEnergy bus = bus_energy(bus_bytes(s.enc.bytes.size(), traffic, static_cast<std::uint64_t>(m.frames() * m.dofs())), opt.bus);
  c.bus = bus.measurements();
  return c;
}

}  // namespace

ClipStudy study_clip(const ClipSpec& spec, const StudyOptions& opt, Runner& runner, const ProgressFn& progress) {
  auto stage = [&](const std::string& s) {
    if (progress) progress(spec.clip, s);
  };
  stage("read");
  ReadOptions ro;
  ro.fps = spec.source_fps;
  Motion m = read_amc(spec.file, read_asf(spec.asf, ro), ro);
  if (opt.fps > 0 && opt.fps < m.fps) m = resample(m, opt.fps);

  ClipStudy c;
  c.motion = spec.motion;
  c.clip = spec.clip;
  c.source = spec.file.filename().string();
  c.asf = spec.asf.filename().string();
  c.frames = static_cast<std::size_t>(m.frames());
  c.dofs = static_cast<std::size_t>(m.dofs());
  c.fps = m.fps;
  c.source_fps = spec.source_fps;
  c.duration_s = m.duration_s();
  c.raw_bytes = bapindex::raw_bytes(c.frames, c.dofs);
  c.metres_per_unit = m.skeleton.metres_per_unit;

  ForwardKinematics fk(m.skeleton);
  const JointPositions original = fk.positions(m.X);

  stage("mpeg4");
  Stream mp = encode_with("mpeg4", {}, m);
  c.mpeg4 = figures_of(mp, m, fk, original, opt);
  c.mpeg4_encode = time_op([&] { (void)mp.codec->encode(m); }, 3, 0.02);

  stage("bapindex minimum size");
  const int whole = static_cast<int>(c.frames) - 1;  // nd = n − 1: all of d in one segment
  Stream b0 = encode_with("bapindex", bai_options(0, 8, whole, false, false), m);
  Stream b6 = encode_with("bapindex", bai_options(6, 8, whole, false, false), m);
  c.bai_fdf0 = figures_of(b0, m, fk, original, opt);
  c.bai_fdf6 = figures_of(b6, m, fk, original, opt);

  // Table 2: the budget is MPEG-4's size (eq. 6 with f = S_mpeg4 / 4mn).
  c.f = static_cast<double>(c.mpeg4.bytes) / static_cast<double>(c.raw_bytes);
  c.budget_bytes = static_cast<std::size_t>(std::floor(c.f * static_cast<double>(c.raw_bytes)));
  const int nd_min = std::min<int>(opt.nd_min, std::max(1, whole));
  c.nd_step = opt.nd_step > 0 ? opt.nd_step : auto_nd_step(c.frames, nd_min, opt.max_nd_values);

  bapindex::SearchOptions so;
  so.f = c.f;
  so.bits = {8};
  so.packs = {false};
  so.nd_min = nd_min;
  so.nd_step = c.nd_step;

  stage("QCP search b=8");
  bapindex::SearchResult r8;
  std::vector<double> search_ms;
  for (int rep = 0; rep < std::max(1, opt.search_reps); ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    r8 = bapindex::qcp_search(m, so);
    search_ms.push_back(ms_since(t0));
  }
  c.qcp_search = timing_of(search_ms);
  for (const auto& g : r8.grid) {
    report::GridCell cell;
    cell.fdf = g.fdf;
    cell.nd = g.nd;
    cell.bits = g.bits;
    cell.packed = g.packed;
    cell.size_bytes = g.size_bytes;
    cell.file_bytes = g.size_bytes + bapindex::kFileOverheadBytes;
    cell.def = g.def;
    cell.max_error = g.max_error;
    cell.feasible = g.feasible;
    c.grid8.push_back(cell);
  }
  std::vector<double> fs = opt.curve_f;
  if (fs.empty())
    for (int k = 2; k <= 60; ++k) fs.push_back(k / 100.0);
  for (const auto& p : bapindex::def_t_curve(r8, fs)) {
    report::CurveCell cc;
    cc.f = p.f;
    cc.feasible = p.feasible;
    cc.fdf = p.point.fdf;
    cc.nd = p.point.nd;
    cc.file_bytes = p.point.size_bytes + bapindex::kFileOverheadBytes;
    cc.def = p.point.def;
    c.curve.push_back(cc);
  }
  Stream s8 = encode_with("bapindex", bai_options(r8.best.fdf, 8, r8.best.nd, false, false), m);
  c.bai8_stream = figures_of(s8, m, fk, original, opt);
  c.bai8 = choice_of(r8, c.bai8_stream);
  c.bai_encode = time_op([&] { (void)s8.codec->encode(m); }, 3, 0.02);

  stage("QCP search packed b=4..8");
  bapindex::SearchOptions sp = so;
  sp.bits = opt.packed_bits;
  sp.packs = {true};
  bapindex::SearchResult rp = bapindex::qcp_search(m, sp);
  Stream spk = encode_with("bapindex", bai_options(rp.best.fdf, rp.best.bits, rp.best.nd, true, false), m);
  c.bai_packed_stream = figures_of(spk, m, fk, original, opt);
  c.bai_packed = choice_of(rp, c.bai_packed_stream);

  std::optional<Stream> scl;
  if (opt.closed_loop) {
    stage("QCP search b=8 closed-loop");
    bapindex::SearchOptions sc = so;
    sc.base.closed_loop = true;
    bapindex::SearchResult rc = bapindex::qcp_search(m, sc);
    scl = encode_with("bapindex", bai_options(rc.best.fdf, 8, rc.best.nd, false, true), m);
    c.bai_closed_stream = figures_of(*scl, m, fk, original, opt);
    c.bai_closed = choice_of(rc, c.bai_closed_stream);
    for (const auto& p : bapindex::def_t_curve(rc, fs))  // Fig. 5's closed-loop curve
      c.curve_closed.push_back({p.f, p.feasible, p.point.fdf, p.point.nd,
                                p.point.size_bytes + bapindex::kFileOverheadBytes, p.point.def});
  }

  stage("decode cost");
  // --codecs: streams left out are not timed; their cost cells say so.
  auto cost = [&](const std::string& stream, const std::string& codec, const std::string& label, const Stream& st) {
    if (opt.measures(stream, codec)) return decode_cost(runner, label, st, m, opt);
    report::DecodeCost d;
    const std::string why = "not selected (--codecs)";
    d.cycles_per_frame = Measurement::unavailable("cycles_per_frame", "cycles", why);
    d.instructions_per_frame = Measurement::unavailable("instructions_per_frame", "instructions", why);
    d.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J", why);
    d.ns_per_frame = Measurement::unavailable("wall_ns_per_frame", "ns", why);
    return d;
  };
  c.mpeg4_decode = cost("mpeg4", "mpeg4", spec.clip + " mpeg4", mp);
  c.bai8_decode = cost("bai8", "bapindex", spec.clip + " bapindex b=8", s8);
  c.bai_packed_decode = cost("bai_packed", "bapindex", spec.clip + " bapindex packed", spk);
  if (scl) {
    c.bai_closed_decode = cost("bai_closed", "bapindex", spec.clip + " bapindex closed-loop", *scl);
  } else {
    const std::string why = "closed-loop search not run (--no-closed-loop)";
    c.bai_closed_decode.cycles_per_frame = Measurement::unavailable("cycles_per_frame", "cycles", why);
    c.bai_closed_decode.instructions_per_frame = Measurement::unavailable("instructions_per_frame", "instructions", why);
    c.bai_closed_decode.energy_per_frame_J = Measurement::unavailable("energy_per_frame", "J", why);
    c.bai_closed_decode.ns_per_frame = Measurement::unavailable("wall_ns_per_frame", "ns", why);
  }
  return c;
}

}  // namespace bap::bench
