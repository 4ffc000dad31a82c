// RAPL through the powercap sysfs interface (Intel, and AMD on recent kernels, both as intel-rapl:N).
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <regex>

#include "energy/clock.h"
#include "energy/impl/sysfs.h"
#include "energy/rapl.h"

namespace bap {
namespace {
using energy_impl::errno_text;
using energy_impl::parse_u64;
using energy_impl::read_small_file;

std::string platypus_advice(const std::filesystem::path& file) {
  return fmt::format(
      "{}: {}: energy_uj has been readable by root only since the PLATYPUS fix (CVE-2020-8694, Linux 5.10 and "
      "stable kernels from November 2020); run as root, or grant read access until reboot with "
      "`sudo chmod a+r /sys/class/powercap/intel-rapl:*/energy_uj /sys/class/powercap/intel-rapl:*:*/energy_uj` "
      "(a udev rule or systemd-tmpfiles entry makes it permanent; it reopens the PLATYPUS side channel to those users)",
      file.string(), errno_text(EACCES));
}

class PowercapReader final : public RaplReader {
 public:
  PowercapReader(std::vector<RaplDomain> domains, std::vector<std::filesystem::path> files,
                 std::vector<std::pair<std::string, std::string>> skipped)
      : files_(std::move(files)) {
    domains_ = std::move(domains);
    skipped_ = std::move(skipped);
  }
  RaplSource source() const override { return RaplSource::powercap; }
  RaplSample sample() const override {
    RaplSample s;
    s.raw.reserve(files_.size());
    for (const auto& f : files_) {
      auto t = read_small_file(f, 64);
      s.raw.push_back(t.ok() ? parse_u64(t.text) : std::nullopt);
    }
    s.t_ns = steady_now_ns();
    return s;
  }

 private:
  std::vector<std::filesystem::path> files_;
};
}  // namespace

RaplOpen open_powercap_reader(const std::filesystem::path& root) {
  RaplOpen out;
  auto dir = energy_impl::under_root(root, "/sys/class/powercap");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    out.why_not = fmt::format("{} absent (no powercap driver: kernel without CONFIG_INTEL_RAPL, or a VM without RAPL)",
                              dir.string());
    return out;
  }
  static const std::regex zone_re(R"(intel-rapl:(\d+)(?::(\d+))?)");
  std::vector<std::string> zones;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::string n = entry.path().filename().string();
    if (std::regex_match(n, zone_re)) zones.push_back(n);
  }
  std::sort(zones.begin(), zones.end());
  if (zones.empty()) {
    out.why_not = dir.string() + " has no intel-rapl:N zones (the RAPL powercap driver is not loaded)";
    return out;
  }
  std::vector<RaplDomain> domains;
  std::vector<std::filesystem::path> files;
  std::vector<std::pair<std::string, std::string>> skipped;
  std::vector<std::string> denied;
  for (const auto& zone : zones) {
    auto zdir = dir / zone;
    auto name = read_small_file(zdir / "name");
    std::string dname = name.ok() && !name.text.empty() ? name.text : zone;
    std::smatch m;
    std::regex_match(zone, m, zone_re);
    if (m[2].matched) {
      // A subzone: qualify it by its parent ("package-0:core").
      auto parent = read_small_file(dir / ("intel-rapl:" + m[1].str()) / "name");
      dname = (parent.ok() ? parent.text : "intel-rapl:" + m[1].str()) + ":" + dname;
    }
    auto energy_path = zdir / "energy_uj";
    auto energy = read_small_file(energy_path, 64);
    if (!energy.ok()) {
      if (energy.error == EACCES || energy.error == EPERM) {
        denied.push_back(platypus_advice(energy_path));
        skipped.push_back({dname, platypus_advice(energy_path)});
      } else if (energy.error == ENOENT) {
        skipped.push_back({dname, fmt::format("{} missing: the domain is listed but has no energy counter",
                                              energy_path.string())});
      } else {
        skipped.push_back({dname, fmt::format("{}: {}", energy_path.string(), errno_text(energy.error))});
      }
      continue;
    }
    if (!parse_u64(energy.text)) {
      skipped.push_back({dname, fmt::format("{}: not a number: '{}'", energy_path.string(), energy.text)});
      continue;
    }
    auto range_path = zdir / "max_energy_range_uj";
    auto range = read_small_file(range_path, 64);
    auto range_v = range.ok() ? parse_u64(range.text) : std::nullopt;
    if (!range_v || *range_v == 0) {
      skipped.push_back({dname, fmt::format("{} unreadable or zero: wraparound cannot be handled", range_path.string())});
      continue;
    }
    RaplDomain d;
    d.name = dname;
    d.id = zone;
    d.joules_per_unit = 1e-6;
    d.wrap_modulus = *range_v;
    auto max_power = read_small_file(zdir / "constraint_0_max_power_uw", 64);
    if (auto p = max_power.ok() ? parse_u64(max_power.text) : std::nullopt; p && *p > 0) {
      d.max_power_w = static_cast<double>(*p) / 1e6;
      d.max_power_known = true;
    }
    domains.push_back(std::move(d));
    files.push_back(energy_path);
  }
  if (domains.empty()) {
    out.why_not = !denied.empty() ? denied.front() : fmt::format("no readable domain under {}: {}", dir.string(),
                                                                 skipped.empty() ? "" : skipped.front().second);
    return out;
  }
  out.reader = std::make_unique<PowercapReader>(std::move(domains), std::move(files), std::move(skipped));
  return out;
}

}  // namespace bap
