#include "bench/runner/duet_worker.h"

#include <fmt/format.h>
#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <random>
#include <sstream>

#include "base/error.h"
#include "bench/runner/calibrate.h"
#include "bench/runner/runner.h"
#include "bench/runner/study.h"
#include "codecs/codec.h"
#include "energy/clock.h"
#include "energy/machine_state.h"
#include "reports/csv.h"

namespace bap::bench {
namespace {

std::string token(std::string s) {
  for (char& c : s)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  return s.empty() ? "-" : s;
}

// One stream's bytes copied to kPlacements places (a new offset from a page boundary each) with an output
// matrix each: a batch at placement p decodes copy p into output p. Where the data lies moves a decode's
// cost by percents (bench/runner/study.cpp); the rounds cycle through the placements, so that effect
// enters the paired series as spread instead of a fixed bias between the two processes.
struct Placed {
  std::vector<std::vector<std::byte>> storage;
  std::vector<std::span<const std::byte>> bytes;
  std::vector<MotionMatrix> outs;
  Placed(std::span<const std::byte> src, Eigen::Index rows, Eigen::Index cols) {
    for (std::size_t p = 0; p < DuetWorker::kPlacements; ++p) {
      storage.emplace_back(src.size() + 4096);
      std::byte* base = storage.back().data();
      const std::size_t offset = p * 1088 % 4096;  // a multiple of 64
      std::byte* at = base + ((4096 - reinterpret_cast<std::uintptr_t>(base) % 4096) % 4096 + offset) % 4096;
      std::copy(src.begin(), src.end(), at);
      bytes.emplace_back(at, src.size());
      outs.emplace_back(rows, cols);
    }
  }
};

bool same_bits(const MotionMatrix& a, const MotionMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(float)) == 0;
}

}  // namespace

namespace {

// What the cells' calls refer to, kept alive as long as the worker.
struct CellStore {
  std::deque<PreparedClip> clips;  // deque: the cells hold pointers into them
  std::deque<std::unique_ptr<Codec>> codecs;
  std::deque<Placed> placed;
  std::deque<std::unique_ptr<PoseSampler>> samplers;
  std::deque<std::vector<Eigen::Index>> poses;
  std::deque<std::vector<float>> pose_out;
  StudyParams params;                   // the study's knobs, which the contexts below refer to
  std::deque<StudyContext> searches;    // a searched row's context on one clip
};

using AddCell = std::function<void(DuetCell)>;

// A stream's decode cells: its own codec, then (decoder_paths) each other loop this CPU runs.
void add_decode_cells(CellStore& im, const DuetWorkerOptions& o, const ClipSpec& spec, const ClipDecodes& d,
                      const ClipDecodes::Entry& e, const DuetCell& base, const AddCell& add) {
  const auto frames = d.motion.frames(), dofs = d.motion.dofs();
  const MotionMatrix* ref = &e.stream.decoded;
  std::vector<std::pair<std::string, const Codec*>> decoders{{e.label, e.stream.codec.get()}};
  const CodecEntry& entry = find_codec(e.stream.codec->name());
  if (o.decoder_paths && entry.decoder_choice)
    for (const auto& path : entry.decoder_choice.paths) {
      try {
        if (entry.decoder_choice.resolve(path) != path) continue;
      } catch (const UsageError&) {
        continue;  // this CPU lacks it
      }
      im.codecs.push_back(entry.create({{"decoder", path}}));
      decoders.emplace_back(e.label + "@" + path, im.codecs.back().get());
    }
  for (const auto& decoder : decoders) {
    const std::string& label = decoder.first;
    const Codec* codec = decoder.second;  // not a structured binding: clang 14 cannot capture one
    im.placed.emplace_back(e.stream.enc.bytes, frames, dofs);
    Placed* pl = &im.placed.back();
    DuetCell c = base;
    c.codec = label;
    c.measure = "decode_cpu_ns_per_frame";
    c.unit = "ns";
    c.units_per_call = static_cast<double>(frames);
    const std::string file = spec.clip + " " + label;
    c.call = [codec, pl, file](std::size_t p) { codec->decode(pl->bytes[p], pl->outs[p], file); };
    c.check = [pl, ref, file](std::size_t p) {
      if (!same_bits(pl->outs[p], *ref)) throw std::runtime_error(file + ": decoded output differs from the reference");
    };
    add(std::move(c));
  }
}

// As the frontier's sampling cost: a fixed pseudo-random sequence of frames; one sampler per placement
// (its own copy of the stream and scratch), as the decodes.
void add_sample_cell(CellStore& im, const DuetWorkerOptions& o, const ClipSpec& spec, const ClipDecodes& d,
                     const ClipDecodes::Entry& e, const DuetCell& base, const AddCell& add) {
  const auto frames = d.motion.frames(), dofs = d.motion.dofs();
  const MotionMatrix* ref = &e.stream.decoded;
  im.placed.emplace_back(e.stream.enc.bytes, 1, 1);
  Placed* pl = &im.placed.back();
  std::vector<PoseSampler*> samplers;
  for (std::size_t p = 0; p < DuetWorker::kPlacements; ++p) {
    im.samplers.push_back(e.stream.codec->sampler(pl->bytes[p], spec.clip + " " + e.label));
    samplers.push_back(im.samplers.back().get());
  }
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<Eigen::Index> pick(0, frames - 1);
  im.poses.emplace_back(static_cast<std::size_t>(o.sample_poses));
  for (auto& t : im.poses.back()) t = pick(rng);
  const std::vector<Eigen::Index>* ts = &im.poses.back();
  im.pose_out.emplace_back(static_cast<std::size_t>(dofs));
  std::vector<float>* pose = &im.pose_out.back();
  DuetCell c = base;
  c.codec = e.label;
  c.measure = "sample_cpu_ns_per_pose";
  c.unit = "ns";
  c.units_per_call = static_cast<double>(ts->size());
  c.call = [samplers, ts, pose](std::size_t p) {
    for (Eigen::Index t : *ts) samplers[p]->sample(t, *pose);
  };
  const std::string file = spec.clip + " " + e.label;
  c.check = [ts, pose, ref, file](std::size_t) {
    if (std::memcmp(pose->data(), ref->row(ts->back()).data(), pose->size() * sizeof(float)) != 0)
      throw std::runtime_error(file + ": sampled pose differs from its row of the full decode");
  };
  add(std::move(c));
}

// Table 3's encodes and searches on one clip: each timed row's encoder on what that row encodes, and each
// searched row's search on one thread (the worker's timed thread), at this clip's budget.
void add_table3_cells(CellStore& im, const DuetWorkerOptions& o, const PreparedClip& pc,
                      const std::vector<StudyRowOf>& rows, const DuetCell& base, const AddCell& add) {
  const Motion* m = &pc.decodes->motion;
  if (o.kinds.count("encode"))
    for (const auto& e : pc.decodes->encoders) {
      const Codec* enc = e.codec.get();
      const Motion* input = e.input ? &*e.input : m;
      DuetCell c = base;
      c.codec = pc.study.streams[e.row].label;
      c.measure = "encode_cpu_ms";
      c.call = [enc, input](std::size_t) { (void)enc->encode(*input); };
      c.check = [](std::size_t) {};
      add(std::move(c));
    }
  if (!o.kinds.count("search")) return;
  const report::StudyStream* budget = pc.study.budget();
  for (const auto& [entry, row] : rows) {
    if (!row->search || row->search_timing.empty()) continue;
    StudyContext ctx{*m, im.params};
    ctx.budget_label = budget->label;
    ctx.budget_bytes = pc.study.budget_bytes;
    ctx.budget_fraction = pc.study.f;
    ctx.budget_def = budget->stream.def, ctx.budget_def_cm = budget->stream.def_cm;
    ctx.budget_max_error_cm = budget->stream.max_error_cm;
    im.searches.push_back(std::move(ctx));
    const StudyContext* cp = &im.searches.back();
    const StudyRow* rp = row;
    DuetCell c = base;
    c.codec = row->label;
    c.measure = row->search_timing + "_cpu_ms";
    c.call = [rp, cp](std::size_t) { (void)rp->search(*cp); };
    c.check = [](std::size_t) {};
    add(std::move(c));
  }
}

struct Rate {
  std::string folder;
  double fps;
};

std::vector<Rate> checked_rates(const DuetWorkerOptions& o) {
  std::vector<Rate> rates;
  if (o.fps > 0) rates.push_back({fmt::format("fps{}", report::format_number(o.fps, 3)), o.fps});
  if (o.native) rates.push_back({"native", 0});
  if (rates.empty()) throw UsageError("nothing to time: --fps 0 with --no-native");
  for (const auto& k : o.kinds)
    if (k != "decode" && k != "sample" && k != "encode" && k != "search")
      throw UsageError(fmt::format("--cells: unknown kind '{}' (decode, sample, encode, search)", k));
  return rates;
}

}  // namespace

struct DuetWorker::Impl : CellStore {
  std::map<std::string, std::size_t> index;
};

DuetWorker::DuetWorker(const DuetWorkerOptions& o, const ProgressFn& progress) : impl_(std::make_unique<Impl>()) {
  const std::vector<Rate> rates = checked_rates(o);
  StudyOptions so;
  so.codecs = o.codecs;
  so.fixed_rows = o.fixed_rows;
  so.decoders = study_decoders(o.decoder);  // UsageError when no codec has it, or this CPU lacks it
  Impl& im = *impl_;
  im.params = so.params;
  const std::vector<StudyRowOf> rows = study_rows(im.params);
  const AddCell add = [&](DuetCell c) {
    c.key = token(c.folder) + "/" + token(c.clip) + "/" + token(c.codec) + "/" + token(c.measure);
    im.index[c.key] = cells_.size();
    cells_.push_back(std::move(c));
  };
  for (const auto& r : rates) {
    so.fps = r.fps;
    for (const auto& spec : o.clips) {
      if (progress) progress(r.folder + " " + spec.clip, "prepare");
      im.clips.push_back(prepare_clip(spec, so, progress));
      const PreparedClip& pc = im.clips.back();
      DuetCell base;
      base.folder = r.folder;
      base.clip = spec.clip;
      base.motion = spec.motion;
      base.meter = "thread-cputime";
      for (const auto& e : pc.decodes->entries) {
        if (o.kinds.count("decode")) add_decode_cells(im, o, spec, *pc.decodes, e, base, add);
        if (o.kinds.count("sample") && o.sample_poses > 0) add_sample_cell(im, o, spec, *pc.decodes, e, base, add);
      }
      base.unit = "ms";
      base.unit_scale = 1e-6;
      add_table3_cells(im, o, pc, rows, base, add);
    }
  }
  omp_set_num_threads(1);  // the timed work runs on the pinned thread alone
  if (o.pin_cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(o.pin_cpu, &one);
    if (::sched_setaffinity(0, sizeof(one), &one) != 0)
      throw UsageError(fmt::format("--pin-cpu {}: sched_setaffinity: {}", o.pin_cpu, std::strerror(errno)));
  }
}

DuetWorker::~DuetWorker() = default;

const DuetCell& DuetWorker::cell(const std::string& key) const {
  auto it = impl_->index.find(key);
  if (it == impl_->index.end()) throw UsageError("unknown cell " + key);
  return cells_[it->second];
}

std::size_t DuetWorker::calibrate(const std::string& key, double rep_seconds) {
  const DuetCell& c = cell(key);
  c.call(0);  // once untimed: first-touch page faults and cold caches stay out of the count
  c.check(0);
  return calls_for([&c] { c.call(0); }, rep_seconds);
}

DuetWorker::Batch DuetWorker::batch(const std::string& key, std::size_t calls, std::size_t reps, std::size_t placement) {
  const DuetCell& c = cell(key);
  const std::size_t p = placement % kPlacements;
  Batch b;
  const auto sw0 = thread_switches();
  const double per = c.unit_scale / (static_cast<double>(std::max<std::size_t>(1, calls)) * c.units_per_call);
  for (std::size_t r = 0; r < std::max<std::size_t>(1, reps); ++r) {
    const std::uint64_t t0 = thread_cpu_now_ns();
    for (std::size_t k = 0; k < std::max<std::size_t>(1, calls); ++k) c.call(p);
    b.values.push_back(static_cast<double>(thread_cpu_now_ns() - t0) * per);
  }
  const auto sw1 = thread_switches();
  c.check(p);  // the work was neither skipped nor wrong
  if (auto n = read_running_tasks()) b.running_tasks = *n;
  if (double l = load_average_1min(); l >= 0) b.load_1min = l;
  if (sw0 && sw1) b.involuntary_switches = static_cast<double>(sw1->involuntary - sw0->involuntary);
  return b;
}

int serve_duet_worker(DuetWorker& w, const std::string& commit, std::istream& in, std::ostream& out) {
  out << "hello bapbench-duet 1 " << token(commit) << "\n";
  for (const auto& c : w.cells())
    out << "cell " << c.key << ' ' << token(c.folder) << ' ' << token(c.clip) << ' ' << token(c.motion) << ' '
        << token(c.codec) << ' ' << token(c.measure) << ' ' << token(c.unit) << ' ' << token(c.meter) << "\n";
  out << "ready " << w.cells().size() << std::endl;
  auto opt = [](const std::optional<double>& v) { return v ? report::format_number(*v, 4) : std::string("-"); };
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cmd, key;
    ls >> cmd;
    try {
      if (cmd == "quit") {
        out << "bye" << std::endl;
        return 0;
      } else if (cmd == "calibrate") {
        double rep_s = 0;
        if (!(ls >> key >> rep_s) || !(rep_s > 0)) throw UsageError("calibrate: want <key> <rep_seconds>");
        const std::size_t calls = w.calibrate(key, rep_s);
        const auto b = w.batch(key, calls, 1, 0);  // what one repetition lasts, for the batch's repetitions
        out << "calls " << calls << ' ' << fmt::format("{:.6g}", b.values.front() * 1e-9 / w.cell(key).unit_scale *
                                                                  static_cast<double>(calls) * w.cell(key).units_per_call)
            << std::endl;
      } else if (cmd == "pin") {
        int cpu = -1;
        if (!(ls >> cpu) || cpu < 0) throw UsageError("pin: want <cpu>");
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(cpu, &one);
        if (::sched_setaffinity(0, sizeof(one), &one) != 0)
          throw UsageError(fmt::format("pin {}: sched_setaffinity: {}", cpu, std::strerror(errno)));
        out << "pinned " << cpu << std::endl;
      } else if (cmd == "batch") {
        std::size_t calls = 0, reps = 0, placement = 0;
        if (!(ls >> key >> calls >> reps >> placement) || calls == 0 || reps == 0)
          throw UsageError("batch: want <key> <calls> <reps> <placement>");
        const auto b = w.batch(key, calls, reps, placement);
        out << "ok " << b.values.size();
        for (double v : b.values) out << ' ' << fmt::format("{:.6g}", v);
        out << " state " << opt(b.running_tasks) << ' ' << opt(b.load_1min) << ' ' << opt(b.involuntary_switches)
            << std::endl;
      } else {
        throw UsageError("unknown request '" + cmd + "'");
      }
    } catch (const std::exception& e) {
      std::string what = e.what();
      std::replace(what.begin(), what.end(), '\n', ' ');
      out << "error " << what << std::endl;
      return 1;
    }
  }
  return 0;  // the coordinator closed the pipe: nothing more to do
}

}  // namespace bap::bench
