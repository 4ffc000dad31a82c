#include "energy/meter_survey.h"

#include <fmt/format.h>

#include "energy/arm_pmu.h"
#include "energy/battery.h"
#include "energy/counters.h"
#include "energy/hwmon.h"
#include "energy/impl/sysfs.h"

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

MeterSurvey survey_meters(const MeterSurveyOptions& options) {
  MeterSurvey p;
  p.machine = read_machine_info(options.root);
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

  // ARM: the core PMU libpfm4 has for each part, and its PMUv3 events where this libpfm4 detected it.
  for (const ArmPmuStatus& s : arm_pmu_status(p.machine.arm_cores)) {
    const std::string name = "pmu:" + (s.pmu.empty() ? s.part : s.pmu);
    if (!s.present) {
      p.meters.push_back({name, "counter", false, s.why});
      for (const char* e : {"CPU_CYCLES", "INST_RETIRED"})
        if (!s.pmu.empty()) p.meters.push_back({"perf:" + s.pmu + "::" + e, "counter", false, "PMU " + s.pmu + " unavailable"});
      continue;
    }
    p.meters.push_back({name, "counter", true, "libpfm4 detected " + s.pmu + " for " + s.cpu});
    CounterGroup arm(s.events, copt);
    arm.start();
    for (std::uint64_t i = 0; i < 2'000'000; ++i) sink = sink + i * i;
    arm.stop();
    const auto counts = arm.read();
    for (std::size_t i = 0; i < s.events.size(); ++i)
      p.meters.push_back({"perf:" + s.events[i], "counter", counts[i].value.has_value(),
                          counts[i].value ? fmt::format("{} {} in a 2M-iteration test loop", *counts[i].value, counts[i].unit)
                                          : counts[i].provenance.detail});
  }

  // Whole-machine meters: hwmon sensors and the battery fuel gauge.
  const std::filesystem::path sysfs = options.sysfs_root.empty() ? energy_impl::under_root(options.root, "/sys") : options.sysfs_root;
  const HwmonScan hw = scan_hwmon(sysfs);
  for (const auto& c : hw.channels) {
    std::string why;
    const auto v = read_hwmon(c, &why);
    const std::string interval = c.interval_s ? fmt::format(", updates every {:g} ms", *c.interval_s * 1e3) : "";
    p.meters.push_back({"hwmon:" + c.chip + "@" + c.device + ":" + c.attribute, "hwmon", v.has_value(),
                        c.kind == HwmonKind::energy
                            ? fmt::format("'{}': energy counter, µJ (read before and after, like RAPL){}; now {:.6g} J", c.label,
                                          interval, v.value_or(0))
                            : fmt::format("'{}': power sensor, µW (sampled and integrated){}; now {:.4g} W", c.label, interval,
                                          v.value_or(0))});
  }
  for (const auto& sk : hw.skipped) p.meters.push_back({"hwmon", "hwmon", false, sk});
  const auto totals = hwmon_total_channels(hw.channels);
  if (totals.empty()) {
    p.hwmon_total = hw.why_none.empty() ? "no hwmon energy or power channel" : hw.why_none;
    p.meters.push_back({"hwmon", "hwmon", false, p.hwmon_total});
  } else {
    for (const auto& c : totals) p.hwmon_total += (p.hwmon_total.empty() ? "" : " + ") + c.id();
  }
  const BatteryScan bat = scan_batteries(sysfs);
  for (const auto& b : bat.batteries) {
    std::string detail;
    if (b.available) {
      const auto v = read_battery(b);
      std::string now;
      if (v && b.counter())
        now = b.reading == BatteryReading::energy_now ? fmt::format("now {:.4g} Wh", v->value / 3600)
                                                      : fmt::format("now {:.4g} mAh at {:.4g} V", v->value / 3.6, v->aux);
      else if (v)
        now = fmt::format("now {:.4g} W", v->value);
      detail = fmt::format("{} ({}), status {}; {}; read over --energy-window work/idle window pairs", to_string(*b.reading),
                           b.unit(), b.status, now);
    } else {
      detail = b.why;
    }
    p.meters.push_back({"battery:" + b.name, "battery", b.available, detail});
  }
  if (const Battery* b = bat.first_available()) p.battery_selected = b->id();
  else {
    p.battery_selected = bat.why_none;
    for (const auto& b : bat.batteries) p.battery_selected += (p.battery_selected.empty() ? "" : "; ") + b.why;
    if (bat.batteries.empty()) p.meters.push_back({"battery", "battery", false, bat.why_none});
  }
  return p;
}

nlohmann::json MeterSurvey::to_json() const {
  nlohmann::json meters_json = nlohmann::json::array();
  for (const auto& m : meters)
    meters_json.push_back({{"meter", m.meter}, {"kind", m.kind}, {"available", m.available}, {"detail", m.detail}});
  nlohmann::json tsc_json = {{"available", tsc.available}};
  if (tsc.available) tsc_json["hz"] = tsc.hz, tsc_json["calibration_ms"] = tsc.calibration_ms;
  else tsc_json["why_unavailable"] = tsc.why_unavailable;
  return {{"machine", machine.to_json()},
          {"tsc", tsc_json},
          {"meters", meters_json},
          {"rapl_selected", rapl_selected.empty() ? nlohmann::json(nullptr) : nlohmann::json(rapl_selected)},
          {"hwmon", hwmon_total},
          {"battery", battery_selected}};
}

std::string MeterSurvey::to_text() const {
  std::string s;
  if (!machine.arm_cores.empty())
    s += fmt::format("cpu:       {} ({}), {} logical CPUs{}\n", machine.model_name, machine.vendor, machine.logical_cpus,
                     machine.hypervisor ? ", under a hypervisor" : "");
  else
    s += fmt::format("cpu:       {} ({}, family {} model {} stepping {}), {} logical CPUs{}\n", machine.model_name,
                   machine.vendor, machine.family ? std::to_string(*machine.family) : "?",
                   machine.model ? std::to_string(*machine.model) : "?",
                   machine.stepping ? std::to_string(*machine.stepping) : "?", machine.logical_cpus,
                   machine.hypervisor ? ", under a hypervisor" : "");
  if (!machine.arm_cores.empty()) {
    std::string codes;
    for (const auto& c : machine.arm_cores)
      if (codes.find(c.code()) == std::string::npos) codes += (codes.empty() ? "" : ", ") + c.code();
    s += fmt::format("midr:      {} (CPU implementer/part rVARIANTpREVISION)\n", codes);
  }
  s += fmt::format("kernel:    {}\n", machine.kernel.empty() ? "unknown" : machine.kernel);
  s += fmt::format("paranoid:  perf_event_paranoid = {}\n",
                   machine.perf_event_paranoid ? describe_perf_event_paranoid(*machine.perf_event_paranoid)
                                               : std::string("unreadable"));
  s += fmt::format("tsc:       {}\n", tsc.label());
  s += fmt::format("rapl:      {}\n", rapl_selected.empty() ? "none available" : "using " + rapl_selected);
  s += fmt::format("hwmon:     {}\n", hwmon_total);
  s += fmt::format("battery:   {}\n", battery_selected);
  s += "\n";
  for (const auto& m : meters)
    s += fmt::format("{:<24} {:<11} {}\n", m.meter, m.available ? "available" : "UNAVAILABLE", m.detail);
  return s;
}

}  // namespace bap
