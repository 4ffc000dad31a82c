#include "energy/hwmon.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>

#include "energy/clock.h"
#include "energy/impl/sysfs.h"

namespace bap {
namespace {
namespace fs = std::filesystem;
using energy_impl::read_small_file;

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// hwmon*/name, or device/name on old drivers.
std::string chip_name(const fs::path& dir) {
  for (const fs::path& p : {dir / "name", dir / "device" / "name"}) {
    auto f = read_small_file(p, 4096);
    if (f.ok() && !f.text.empty()) return f.text;
  }
  return dir.filename().string();
}

std::optional<double> read_seconds_ms(const fs::path& p) {
  auto f = read_small_file(p, 4096);
  if (!f.ok()) return std::nullopt;
  auto v = energy_impl::parse_u64(f.text);
  if (!v || *v == 0) return std::nullopt;
  return static_cast<double>(*v) / 1000.0;
}

}  // namespace

std::string HwmonChannel::id() const {
  return fmt::format("hwmon:{}@{}:{} ({})", chip, device, attribute, label);
}

std::string HwmonChannel::unit() const { return kind == HwmonKind::energy ? "µJ counter" : "µW"; }

HwmonScan scan_hwmon(const fs::path& sysfs_root) {
  HwmonScan scan;
  const fs::path dir = sysfs_root / "class" / "hwmon";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    scan.why_none = dir.string() + " absent (no hwmon drivers)";
    return scan;
  }
  std::vector<fs::path> devices;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().starts_with("hwmon")) devices.push_back(e.path());
  std::sort(devices.begin(), devices.end(), [](const fs::path& a, const fs::path& b) {
    const auto na = a.filename().string(), nb = b.filename().string();
    return na.size() != nb.size() ? na.size() < nb.size() : na < nb;  // hwmon2 before hwmon10
  });
  static const std::regex attr(R"(^(energy|power)([0-9]+)_(input|average)$)");
  for (const fs::path& d : devices) {
    const std::string chip = chip_name(d);
    std::vector<HwmonChannel> found;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(d, ec)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    const std::optional<double> update = read_seconds_ms(d / "update_interval");
    for (const fs::path& f : files) {
      std::smatch m;
      const std::string fname = f.filename().string();
      if (!std::regex_match(fname, m, attr)) continue;
      const std::string base = m[1].str() + m[2].str();
      // power: prefer _average where both exist (one channel, not two)
      if (m[3] == "input" && m[1] == "power" && fs::exists(d / (base + "_average"), ec)) continue;
      HwmonChannel c;
      c.device = d.filename().string();
      c.chip = chip;
      c.attribute = fname;
      c.kind = m[1] == "energy" ? HwmonKind::energy : HwmonKind::power;
      c.path = f;
      for (const fs::path& lp : {d / (base + "_label"), d / (base + "_oem_info"), d / "device" / (base + "_oem_info")}) {
        auto l = read_small_file(lp, 4096);
        if (l.ok() && !l.text.empty()) {
          c.label = l.text;
          break;
        }
      }
      if (c.label.empty()) c.label = base;
      c.interval_s = m[3] == "average" ? read_seconds_ms(d / (base + "_average_interval")) : std::nullopt;
      if (!c.interval_s) c.interval_s = update;
      std::string why;
      if (!read_hwmon(c, &why)) {
        scan.skipped.push_back(fmt::format("{} ({}) {}: {}", c.device, chip, fname, why));
        continue;
      }
      found.push_back(std::move(c));
    }
    if (found.empty()) scan.skipped.push_back(fmt::format("{} ({}): no readable energy or power attributes", d.filename().string(), chip));
    for (auto& c : found) scan.channels.push_back(std::move(c));
  }
  if (scan.channels.empty())
    scan.why_none = fmt::format("no hwmon energy or power sensor under {} ({} devices{})", dir.string(), devices.size(),
                                scan.skipped.empty() ? "" : ": " + scan.skipped.front() + (scan.skipped.size() > 1 ? ", ..." : ""));
  return scan;
}

std::optional<double> read_hwmon(const HwmonChannel& c, std::string* why) {
  auto f = read_small_file(c.path, 4096);
  if (!f.ok()) {
    if (why) *why = c.path.string() + ": " + energy_impl::errno_text(f.error);
    return std::nullopt;
  }
  auto v = energy_impl::parse_u64(f.text);
  if (!v) {
    if (why) *why = c.path.string() + ": '" + f.text.substr(0, 40) + "' is not a whole number";
    return std::nullopt;
  }
  return static_cast<double>(*v) * 1e-6;  // µJ -> J, µW -> W
}

std::vector<HwmonChannel> hwmon_total_channels(const std::vector<HwmonChannel>& channels) {
  for (HwmonKind kind : {HwmonKind::energy, HwmonKind::power}) {
    std::string chip;
    for (const auto& c : channels)
      if (c.kind == kind) {
        chip = c.device;
        break;
      }
    if (chip.empty()) continue;
    std::vector<HwmonChannel> of_chip;
    for (const auto& c : channels)
      if (c.device == chip && c.kind == kind) of_chip.push_back(c);
    for (const char* word : {"module", "socket", "package", "total"}) {
      std::vector<HwmonChannel> picked;
      for (const auto& c : of_chip)
        if (lower(c.label).find(word) != std::string::npos) picked.push_back(c);
      if (!picked.empty()) return picked;
    }
    return of_chip;
  }
  return {};
}

HwmonMeter::HwmonMeter(std::vector<HwmonChannel> channels, std::optional<std::chrono::nanoseconds> period)
    : channels_(std::move(channels)) {
  for (const auto& c : channels_) {
    pollers_.push_back(c.kind == HwmonKind::power ? std::make_unique<energy_impl::Poller>() : nullptr);
    const double s = c.interval_s.value_or(0.05);
    periods_.push_back(period ? *period : std::chrono::nanoseconds(static_cast<long long>(std::clamp(s, 0.001, 1.0) * 1e9)));
  }
  start_.resize(channels_.size());
}

std::string HwmonMeter::source() const {
  std::string s;
  for (const auto& c : channels_)
    s += (s.empty() ? "" : " + ") + c.id() +
         (c.kind == HwmonKind::energy ? " counter" : " power sampled and integrated (trapezoid)");
  return s.empty() ? "hwmon: no channels" : s;
}

void HwmonMeter::begin() {
  t0_ns_ = steady_now_ns();
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    if (pollers_[i]) {
      const HwmonChannel c = channels_[i];
      pollers_[i]->start(
          [c]() -> std::optional<energy_impl::PolledValue> {
            auto v = read_hwmon(c);
            if (!v) return std::nullopt;
            return energy_impl::PolledValue{0, *v, 0};
          },
          periods_[i]);
    } else {
      start_[i] = read_hwmon(channels_[i]);
    }
  }
}

WindowReading HwmonMeter::end() {
  WindowReading r;
  double total = 0, bound = 0;
  std::string detail;
  const double span = static_cast<double>(steady_now_ns() - t0_ns_) / 1e9;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    const HwmonChannel& c = channels_[i];
    if (!pollers_[i]) {
      std::string why;
      auto end = read_hwmon(c, &why);
      if (!start_[i] || !end) {
        r.why = c.id() + ": " + (why.empty() ? "start reading failed" : why);
        return r;
      }
      if (*end < *start_[i]) {
        r.why = fmt::format("{}: counter went backwards ({} -> {} J): reset or wrapped, no figure", c.id(), *start_[i], *end);
        return r;
      }
      if (*end == *start_[i]) {
        r.why = fmt::format("{}: the counter did not move over {:.3f} s: no figure from a reading that did not move",
                            c.id(), span);
        return r;
      }
      const double e = *end - *start_[i];
      // Each end may be stale by one update (1 ms where the chip gives no interval, as RAPL).
      const double u = c.interval_s.value_or(0.001);
      total += e;
      bound += 2 * (span > 0 ? e / span : 0) * u;
      detail += fmt::format("{}{}: {:.6g} J counted", detail.empty() ? "" : "; ", c.label, e);
      continue;
    }
    const auto series = pollers_[i]->stop();
    if (series.size() < 2) {
      r.why = c.id() + fmt::format(": {} readings in the window ({} failed)", series.size(), pollers_[i]->failed_reads());
      return r;
    }
    double e = 0, pmax = 0;
    for (std::size_t k = 1; k < series.size(); ++k) {
      const double dt = static_cast<double>(series[k].t_ns - series[k - 1].t_ns) / 1e9;
      e += 0.5 * (series[k].value + series[k - 1].value) * dt;
      pmax = std::max({pmax, series[k].value, series[k - 1].value});
    }
    // Between samples the power is unknown: the trapezoid is off by at most the spread of the readings
    // over one sampling period or one averaging interval, whichever is longer, at each end and in the middle.
    const double period = static_cast<double>(periods_[i].count()) / 1e9;
    const double u = std::max(period, c.interval_s.value_or(period));
    double pmin = pmax;
    for (const auto& s : series) pmin = std::min(pmin, s.value);
    const double seconds = static_cast<double>(series.back().t_ns - series.front().t_ns) / 1e9;
    total += e;
    bound += 2 * pmax * u + (pmax - pmin) * seconds / std::max<double>(1, static_cast<double>(series.size() - 1));
    detail += fmt::format("{}{}: {} samples every {:.0f} ms, mean {:.4g} W, integrated", detail.empty() ? "" : "; ",
                          c.label, series.size(), period * 1e3, seconds > 0 ? e / seconds : 0.0);
  }
  r.energy_J = total;
  r.uncertainty_J = bound;
  r.detail = detail;
  return r;
}

}  // namespace bap
