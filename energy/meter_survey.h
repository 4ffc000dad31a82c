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
  std::string kind;       // "clock", "counter", "rapl", "hwmon", "battery"
  bool available = false;
  std::string detail;     // what it gives, or why not
};

struct MeterSurveyOptions {
  std::filesystem::path root = "/";     // sysfs/procfs root (fixture trees); counters always probe this machine
  std::vector<std::string> events;      // empty: default_counter_events()
  std::optional<RaplSource> force_rapl;
  // Where hwmon and power_supply are read; empty: <root>/sys.
  std::filesystem::path sysfs_root;
};

struct MeterSurvey {
  MachineInfo machine;
  TscCalibration tsc;
  std::vector<MeterStatus> meters;
  std::string rapl_selected;            // "powercap" / "perf" / "msr", or empty
  std::string hwmon_total;              // the channels `--meters hwmon` sums, or why none
  std::string battery_selected;         // the battery `--meters battery` reads, or why none
  nlohmann::json to_json() const;
  std::string to_text() const;
};

MeterSurvey survey_meters(const MeterSurveyOptions& options = {});

}  // namespace bap
