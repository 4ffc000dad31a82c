#include "energy/probe.h"

#include <fmt/format.h>

#include "energy/counters.h"

namespace bap {
namespace {
std::uint64_t steady_tick_ns() {
  std::uint64_t best = ~0ull;
  for (int i = 0; i < 100; ++i) {
    std::uint64_t a = steady_now_ns(), b = a;
    while (b == a) b = steady_now_ns();
    best = std::min(best, b - a);
  }
  return best;
}
}  // namespace

MeterProbe probe_meters(const MeterProbeOptions& options) {
  MeterProbe p;
  p.machine = probe_machine(options.root);
  p.tsc = calibrate_tsc();
  p.meters.push_back({"clock:steady_clock", "clock", true,
                      fmt::format("monotonic wall time, smallest observed step {} ns", steady_tick_ns())});
  std::string tsc_flags;
  for (const auto& f : p.machine.tsc_flags) tsc_flags += (tsc_flags.empty() ? "" : " ") + f;
  p.meters.push_back({"tsc", "clock", p.tsc.available,
                      p.tsc.available ? fmt::format("{}; cpu flags: {}", p.tsc.label(), tsc_flags.empty() ? "none" : tsc_flags)
                                      : p.tsc.why_unavailable});

  std::vector<std::string> events = options.events.empty() ? default_counter_events() : options.events;
  CounterOptions copt;
  copt.proc_root = options.root;
  CounterGroup group(events, copt);
  group.start();
  volatile std::uint64_t sink = 0;
  for (std::uint64_t i = 0; i < 2'000'000; ++i) sink = sink + i * i;
  group.stop();
  auto values = group.read();
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& ev = group.events()[i];
    const auto& m = values[i];
    std::string detail = m.value ? fmt::format("{} {} in a 2M-iteration test loop ({})", *m.value, m.unit, ev.encoding)
                                 : m.provenance.detail;
    p.meters.push_back({"perf:" + ev.name, "counter", m.value.has_value(), detail});
  }

  RaplOptions ropt;
  ropt.root = options.root;
  ropt.force = options.force_rapl;
  auto sel = select_rapl(ropt);
  // Report every source, including those after the selected one, so the user sees all three.
  for (RaplSource s : {RaplSource::powercap, RaplSource::perf, RaplSource::msr}) {
    const RaplSourceStatus* found = nullptr;
    for (const auto& t : sel.tried)
      if (t.source == s) found = &t;
    std::string name = "rapl:" + std::string(to_string(s));
    if (found) {
      p.meters.push_back({name, "rapl", found->available,
                          found->available && sel.reader && sel.reader->source() == s ? "selected; " + found->detail
                                                                                       : found->detail});
      continue;
    }
    if (options.force_rapl && *options.force_rapl != s) {
      p.meters.push_back({name, "rapl", false, "not tried: another source was forced"});
      continue;
    }
    RaplOpen o;
    if (s == RaplSource::perf) o = open_perf_power_reader(options.root);
    else if (s == RaplSource::msr) o = open_msr_reader(options.root);
    else o = open_powercap_reader(options.root);
    p.meters.push_back({name, "rapl", o.reader != nullptr,
                        o.reader ? "available (not selected: an earlier source was)" : o.why_not});
  }
  if (sel.reader) p.rapl_selected = std::string(to_string(sel.reader->source()));
  return p;
}

nlohmann::json MeterProbe::to_json() const {
  nlohmann::json meters_json = nlohmann::json::array();
  for (const auto& m : meters)
    meters_json.push_back({{"meter", m.meter}, {"kind", m.kind}, {"available", m.available}, {"detail", m.detail}});
  nlohmann::json tsc_json = {{"available", tsc.available}};
  if (tsc.available) tsc_json["hz"] = tsc.hz, tsc_json["calibration_ms"] = tsc.calibration_ms;
  else tsc_json["why_unavailable"] = tsc.why_unavailable;
  return {{"machine", machine.to_json()},
          {"tsc", tsc_json},
          {"meters", meters_json},
          {"rapl_selected", rapl_selected.empty() ? nlohmann::json(nullptr) : nlohmann::json(rapl_selected)}};
}

std::string MeterProbe::to_text() const {
  std::string s;
  s += fmt::format("cpu:       {} ({}, family {} model {} stepping {}), {} logical CPUs{}\n", machine.model_name,
                   machine.vendor, machine.family ? std::to_string(*machine.family) : "?",
                   machine.model ? std::to_string(*machine.model) : "?",
                   machine.stepping ? std::to_string(*machine.stepping) : "?", machine.logical_cpus,
                   machine.hypervisor ? ", under a hypervisor" : "");
  s += fmt::format("kernel:    {}\n", machine.kernel.empty() ? "unknown" : machine.kernel);
  s += fmt::format("paranoid:  perf_event_paranoid = {}\n",
                   machine.perf_event_paranoid ? describe_perf_event_paranoid(*machine.perf_event_paranoid)
                                               : std::string("unreadable"));
  s += fmt::format("tsc:       {}\n", tsc.label());
  s += fmt::format("rapl:      {}\n", rapl_selected.empty() ? "none available" : "using " + rapl_selected);
  s += "\n";
  for (const auto& m : meters)
    s += fmt::format("{:<24} {:<11} {}\n", m.meter, m.available ? "available" : "UNAVAILABLE", m.detail);
  return s;
}

}  // namespace bap
