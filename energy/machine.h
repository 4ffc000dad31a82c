#pragma once
// Facts about the machine that every report records (machine.json): CPU, caches, kernel, perf limits.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap {

struct CacheLevel {
  int level = 0;
  std::string type;          // "Data", "Instruction", "Unified"
  std::uint64_t size_bytes = 0;
  std::string shared_cpus;   // sysfs shared_cpu_list, e.g. "0-1"
};

struct MachineInfo {
  std::string vendor;        // /proc/cpuinfo vendor_id: "AuthenticAMD", "GenuineIntel"
  std::string model_name;    // "AMD EPYC"
  std::optional<int> family, model, stepping;
  int logical_cpus = 0;      // processors listed in /proc/cpuinfo
  std::optional<int> physical_cores;  // distinct (physical id, core id) pairs
  std::vector<CacheLevel> caches;     // from sysfs cpu0/cache; empty when sysfs has none
  std::optional<std::uint64_t> cpuinfo_cache_bytes;  // "cache size" line, the fallback
  std::vector<std::string> tsc_flags;  // the TSC-related flags present: tsc, constant_tsc, nonstop_tsc, ...
  bool hypervisor = false;
  std::string kernel;        // "Linux 6.18.44 #1 SMP ... x86_64"
  std::optional<int> perf_event_paranoid;
  std::vector<std::string> notes;  // what could not be read, and why

  bool is_amd() const { return vendor == "AuthenticAMD" || vendor == "HygonGenuine"; }
  bool is_intel() const { return vendor == "GenuineIntel"; }
  nlohmann::json to_json() const;
};

// Reads /proc/cpuinfo, /sys/devices/system/cpu/cpu0/cache, /proc/sys/kernel/* under `root`
// (fixture trees in tests). With root "/", the kernel string comes from uname().
MachineInfo probe_machine(const std::filesystem::path& root = "/");

// /proc/sys/kernel/perf_event_paranoid under root; empty when unreadable.
std::optional<int> read_perf_event_paranoid(const std::filesystem::path& root = "/");

// What a paranoid level allows, in one line ("2: user-space measurement of own processes only").
std::string describe_perf_event_paranoid(int level);

}  // namespace bap
