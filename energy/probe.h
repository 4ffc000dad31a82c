#pragma once
// What `bapbench meters` reports: every meter and default event on this machine, available or not and why.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "energy/clock.h"
#include "energy/machine.h"
#include "energy/rapl.h"

namespace bap {

struct MeterStatus {
  std::string meter;      // "clock:steady_clock", "tsc", "perf:cycles", "rapl:powercap"
  std::string kind;       // "clock", "counter", "rapl"
  bool available = false;
  std::string detail;     // what it gives, or why not
};

struct MeterProbeOptions {
  std::filesystem::path root = "/";     // sysfs/procfs root (fixture trees); counters always probe this machine
  std::vector<std::string> events;      // empty: default_counter_events()
  std::optional<RaplSource> force_rapl;
};

struct MeterProbe {
  MachineInfo machine;
  TscCalibration tsc;
  std::vector<MeterStatus> meters;
  std::string rapl_selected;            // "powercap" / "perf" / "msr", or empty
  nlohmann::json to_json() const;
  std::string to_text() const;
};

MeterProbe probe_meters(const MeterProbeOptions& options = {});

}  // namespace bap
