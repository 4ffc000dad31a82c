#include "energy/arm_pmu.h"

#include <fmt/format.h>
#include <perfmon/pfmlib.h>

#include <algorithm>
#include <cstring>

#include "energy/counters.h"

namespace bap {
namespace {

struct Found {
  bool known = false, present = false;
};

// libpfm4 looks PMUs up by enum, not by name: walk them all.
Found find_pmu(const std::string& name) {
  Found f;
  if (!pfm_init_error().empty()) return f;
  for (int p = PFM_PMU_NONE + 1; p < PFM_PMU_MAX; ++p) {
    pfm_pmu_info_t info;
    std::memset(&info, 0, sizeof info);
    info.size = sizeof info;
    if (pfm_get_pmu_info(static_cast<pfm_pmu_t>(p), &info) != PFM_SUCCESS || !info.name) continue;
    if (name == info.name) {
      f.known = true;
      f.present = info.is_present != 0;
      return f;
    }
  }
  return f;
}

}  // namespace

std::vector<ArmPmuStatus> arm_pmu_status(const std::vector<ArmMidr>& cores) {
  std::vector<ArmPmuStatus> out;
  std::vector<std::string> seen;
  for (const auto& c : cores) {
    const std::string key = fmt::format("{}/{}", c.implementer, c.part);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    ArmPmuStatus s;
    s.cpu = fmt::format("{} ({})", c.name(), c.code());
    s.pmu = c.libpfm_pmu();
    s.part = c.part_name().empty() ? fmt::format("{:#04x}/{:#05x}", c.implementer, c.part) : c.part_name();
    if (s.pmu.empty()) {
      s.why = fmt::format("libpfm4 has no core PMU table for {}: the generic perf cycles and instructions "
                          "(PMUv3 architected events) still count", s.cpu);
      out.push_back(std::move(s));
      continue;
    }
    const Found f = find_pmu(s.pmu);
    s.in_libpfm = f.known;
    s.present = f.present;
    if (!f.known)
      s.why = fmt::format("this libpfm4 build has no {} table (its ARM tables are built only into ARM builds, and "
                          "newer tables such as arm_a76 are missing from older versions)", s.pmu);
    else if (!f.present)
      s.why = fmt::format("libpfm4 knows {} but did not detect it here (it reads this machine's /proc/cpuinfo, "
                          "not a fixture's; or a VM hides the PMU)", s.pmu);
    else
      s.events = {s.pmu + "::CPU_CYCLES", s.pmu + "::INST_RETIRED"};
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace bap
