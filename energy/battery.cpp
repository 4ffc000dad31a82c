#include "energy/battery.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "energy/clock.h"
#include "energy/impl/sysfs.h"

namespace bap {
namespace {
namespace fs = std::filesystem;
using energy_impl::PolledValue;
using energy_impl::read_small_file;

std::optional<std::int64_t> read_int(const fs::path& p, std::string* why) {
  auto f = read_small_file(p, 4096);
  if (!f.ok()) {
    if (why) *why = p.string() + ": " + energy_impl::errno_text(f.error);
    return std::nullopt;
  }
  auto v = energy_impl::parse_i64(f.text);
  if (!v && why) *why = p.string() + ": '" + f.text.substr(0, 40) + "' is not a whole number";
  return v;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

constexpr double kMicroHour = 3.6e-3;  // 1 µWh = 3.6 mJ; 1 µAh = 3.6 mC
}  // namespace

std::string_view to_string(BatteryReading r) {
  switch (r) {
    case BatteryReading::energy_now: return "energy_now";
    case BatteryReading::charge_counter: return "charge_counter";
    case BatteryReading::charge_now: return "charge_now";
    case BatteryReading::power_now: return "power_now";
    case BatteryReading::current_now: break;
  }
  return "current_now";
}

std::string Battery::unit() const {
  if (!reading) return "";
  switch (*reading) {
    case BatteryReading::energy_now: return "µWh";
    case BatteryReading::charge_counter:
    case BatteryReading::charge_now: return "µAh × voltage_now µV";
    case BatteryReading::power_now: return "µW";
    case BatteryReading::current_now: break;
  }
  return "µA × voltage_now µV";
}

std::string Battery::id() const {
  return reading ? fmt::format("battery:{} {} ({})", name, to_string(*reading), unit()) : "battery:" + name;
}

const Battery* BatteryScan::first_available() const {
  for (const auto& b : batteries)
    if (b.available) return &b;
  return nullptr;
}

std::string read_battery_status(const Battery& b) {
  auto f = read_small_file(b.dir / "status", 4096);
  return f.ok() ? f.text : "unreadable (" + energy_impl::errno_text(f.error) + ")";
}

std::optional<PolledValue> read_battery(const Battery& b, std::string* why) {
  if (!b.reading) {
    if (why) *why = b.name + ": no reading";
    return std::nullopt;
  }
  const std::string attr(to_string(*b.reading));
  auto v = read_int(b.dir / attr, why);
  if (!v) return std::nullopt;
  PolledValue p;
  switch (*b.reading) {
    case BatteryReading::energy_now: p.value = static_cast<double>(*v) * kMicroHour; return p;
    case BatteryReading::power_now: p.value = std::fabs(static_cast<double>(*v)) * 1e-6; return p;
    case BatteryReading::charge_counter:
    case BatteryReading::charge_now:
    case BatteryReading::current_now: break;
  }
  auto volts = read_int(b.dir / "voltage_now", why);
  if (!volts) return std::nullopt;
  if (*volts <= 0) {
    if (why) *why = (b.dir / "voltage_now").string() + fmt::format(": {} µV is not a battery voltage", *volts);
    return std::nullopt;
  }
  const double V = static_cast<double>(*volts) * 1e-6;
  if (*b.reading == BatteryReading::current_now) {
    // The sign convention differs between drivers: the magnitude is the discharge current.
    p.value = std::fabs(static_cast<double>(*v)) * 1e-6 * V;
    return p;
  }
  p.value = static_cast<double>(*v) * kMicroHour;  // C
  p.aux = V;
  return p;
}

BatteryScan scan_batteries(const fs::path& sysfs_root) {
  BatteryScan scan;
  const fs::path dir = sysfs_root / "class" / "power_supply";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    scan.why_none = dir.string() + " absent (no power supply class)";
    return scan;
  }
  std::vector<fs::path> supplies;
  for (const auto& e : fs::directory_iterator(dir, ec)) supplies.push_back(e.path());
  std::sort(supplies.begin(), supplies.end());
  for (const fs::path& d : supplies) {
    const auto type = read_small_file(d / "type", 4096);
    if (!type.ok()) continue;
    if (type.text == "Mains" || type.text == "USB" || type.text.starts_with("USB_")) {
      const auto online = read_small_file(d / "online", 4096);
      if (online.ok() && online.text == "1") scan.mains_online.push_back(d.filename().string() + " (" + type.text + ")");
      continue;
    }
    if (type.text != "Battery") continue;
    Battery b;
    b.name = d.filename().string();
    b.dir = d;
    b.status = read_battery_status(b);
    const bool has_voltage = fs::exists(d / "voltage_now", ec);
    for (BatteryReading r : {BatteryReading::energy_now, BatteryReading::charge_counter, BatteryReading::charge_now,
                             BatteryReading::power_now, BatteryReading::current_now}) {
      const std::string attr(to_string(r));
      if (!fs::exists(d / attr, ec)) continue;
      b.present.push_back(attr);
      const bool needs_voltage = r == BatteryReading::charge_counter || r == BatteryReading::charge_now ||
                                 r == BatteryReading::current_now;
      if (b.reading || (needs_voltage && !has_voltage)) continue;
      Battery trial = b;
      trial.reading = r;
      std::string why;
      if (read_battery(trial, &why)) b.reading = r;
      else if (b.why.empty()) b.why = why;
    }
    if (!b.reading) {
      b.why = b.present.empty() ? b.name + ": none of energy_now, charge_counter, charge_now, power_now, current_now"
                                : b.name + ": no usable reading (" + (b.why.empty() ? "charge/current without voltage_now" : b.why) + ")";
    } else if (b.status != "Discharging") {
      std::string mains;
      for (const auto& m : scan.mains_online) mains += (mains.empty() ? "" : ", ") + m;
      b.why = fmt::format("{}: status is {}{}: the fuel gauge measures the machine only while it discharges; "
                          "unplug it", b.name, b.status, mains.empty() ? "" : " (on AC power: " + mains + " online)");
    } else {
      b.available = true;
      b.why.clear();
    }
    scan.batteries.push_back(std::move(b));
  }
  // A Mains supply listed after the battery: mention it on the batteries read before it.
  for (auto& b : scan.batteries)
    if (!b.available && b.reading && b.why.find("on AC power") == std::string::npos && !scan.mains_online.empty()) {
      std::string mains;
      for (const auto& m : scan.mains_online) mains += (mains.empty() ? "" : ", ") + m;
      b.why = fmt::format("{}: status is {} (on AC power: {} online): the fuel gauge measures the machine only while it "
                          "discharges; unplug it", b.name, b.status, mains);
    }
  if (scan.batteries.empty()) scan.why_none = "no power supply of type Battery under " + dir.string();
  return scan;
}

StepAnalysis analyse_steps(const std::vector<PolledValue>& s, bool charge) {
  StepAnalysis a;
  std::vector<std::size_t> at;  // indices of the readings that changed
  for (std::size_t k = 1; k < s.size(); ++k)
    if (s[k].value != s[k - 1].value) at.push_back(k);
  a.changes = at.size();
  if (at.size() < 2) {
    a.why = fmt::format("the reading moved {} time{} in {} readings: a figure needs at least two steps seen "
                        "(never one from a reading that did not move); lengthen --energy-window",
                        at.size(), at.size() == 1 ? "" : "s", s.size());
    return a;
  }
  double volts = 0;
  if (charge) {
    for (std::size_t k = at.front(); k <= at.back(); ++k) volts += s[k].aux;
    volts /= static_cast<double>(at.back() - at.front() + 1);
  }
  const double scale = charge ? volts : 1.0;
  std::vector<double> steps, gaps;
  for (std::size_t j = 0; j < at.size(); ++j) {
    steps.push_back(std::fabs(s[at[j]].value - s[at[j] - 1].value) * scale);
    if (j > 0) gaps.push_back(static_cast<double>(s[at[j]].t_ns - s[at[j - 1]].t_ns) / 1e9);
  }
  a.step_J = median(steps);
  a.update_s = median(gaps);
  a.span_s = static_cast<double>(s[at.back()].t_ns - s[at.front()].t_ns) / 1e9;
  a.span_J = (s[at.front()].value - s[at.back()].value) * scale;
  if (a.span_J <= 0) {
    a.why = fmt::format("the reading rose by {:.4g} J over {:.2f} s: the battery was charging", -a.span_J, a.span_s);
    return a;
  }
  a.power_W = a.span_J / a.span_s;
  return a;
}

std::chrono::nanoseconds battery_poll_period(std::chrono::nanoseconds window) {
  return std::clamp(window / 1000, std::chrono::nanoseconds(std::chrono::milliseconds(5)),
                    std::chrono::nanoseconds(std::chrono::milliseconds(100)));
}

BatteryMeter::BatteryMeter(Battery battery, std::chrono::nanoseconds poll) : battery_(std::move(battery)), poll_(poll) {}

std::string BatteryMeter::source() const {
  return fmt::format("{}, read every {:.0f} ms", battery_.id(), static_cast<double>(poll_.count()) / 1e6);
}

void BatteryMeter::begin() {
  status_begin_ = read_battery_status(battery_);
  t0_ns_ = steady_now_ns();
  const Battery b = battery_;
  poller_.start([b] { return read_battery(b); }, poll_);
}

WindowReading BatteryMeter::end() {
  WindowReading r;
  const auto series = poller_.stop();
  const std::string status_end = read_battery_status(battery_);
  if (status_begin_ != "Discharging" || status_end != "Discharging") {
    r.why = fmt::format("{}: status was {} at the start and {} at the end of the window: no figure unless discharging",
                        battery_.name, status_begin_, status_end);
    return r;
  }
  if (series.size() < 2) {
    r.why = fmt::format("{}: {} readings in the window ({} failed)", battery_.id(), series.size(), poller_.failed_reads());
    return r;
  }
  const double window_s = static_cast<double>(series.back().t_ns - series.front().t_ns) / 1e9;
  const double poll_s = static_cast<double>(poll_.count()) / 1e9;
  const StepAnalysis a = analyse_steps(series, battery_.reading == BatteryReading::charge_counter ||
                                                   battery_.reading == BatteryReading::charge_now);
  if (!a.power_W) {
    r.why = battery_.id() + ": " + a.why;
    return r;
  }
  if (battery_.counter()) {
    // Each step seen is the gauge's value at some moment within one poll period before it was seen, true
    // to within one step: each end of the span is off by at most q + P·poll. The power over the span is
    // taken for the whole window (the ends, up to one update period U each, are not seen).
    r.energy_J = *a.power_W * window_s;
    const double per_end = a.step_J + *a.power_W * poll_s;
    r.uncertainty_J = window_s * 2 * per_end / a.span_s;
    r.detail = fmt::format("{} steps of {:.4g} J about every {:.3g} s seen over {:.2f} of {:.2f} s, {:.4g} W",
                           a.changes - 1, a.step_J, a.update_s, a.span_s, window_s, *a.power_W);
    return r;
  }
  // A power reading (power_now, current_now × voltage_now): integrated over the window by the trapezoid rule;
  // each reading may be one update period old.
  double e = 0, pmax = 0;
  for (std::size_t k = 1; k < series.size(); ++k) {
    e += 0.5 * (series[k].value + series[k - 1].value) * static_cast<double>(series[k].t_ns - series[k - 1].t_ns) / 1e9;
    pmax = std::max(pmax, series[k].value);
  }
  r.energy_J = e;
  // each reading may be one update period old (the ends), and off by half its step (throughout).
  r.uncertainty_J = 2 * pmax * (a.update_s + poll_s) + 0.5 * a.step_J * window_s;
  r.detail = fmt::format("{} power readings ({} changes, about every {:.3g} s) integrated over {:.2f} s, mean {:.4g} W",
                         series.size(), a.changes, a.update_s, window_s, window_s > 0 ? e / window_s : 0.0);
  return r;
}

}  // namespace bap
