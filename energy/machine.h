#pragma once
// Facts about the machine that every report records (machine.json): CPU, caches, kernel, perf limits.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "energy/cpu_identity.h"

namespace bap {

struct CacheLevel {
  int level = 0;
  std::string type;          // "Data", "Instruction", "Unified"
  std::uint64_t size_bytes = 0;
  std::string shared_cpus;   // sysfs shared_cpu_list, e.g. "0-1"
};

// A value read from /sys or /proc, or why it could not be read. machine.json writes the number or text,
// or "unavailable: <why>"; never a made-up zero.
struct SysFact {
  std::optional<std::string> text;
  std::optional<double> number;
  std::string why;  // set when neither is
  nlohmann::json to_json() const;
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
  std::optional<int> sockets;         // distinct physical ids
  SysFact threads_per_core;           // logical CPUs / physical cores
  SysFact smt_active, smt_control;    // /sys/devices/system/cpu/smt/{active,control}
  SysFact governor, scaling_driver;   // cpu0/cpufreq/scaling_{governor,driver}
  SysFact min_mhz, max_mhz, current_mhz;       // cpu0/cpufreq/scaling_{min,max,cur}_freq
  SysFact hw_min_mhz, hw_max_mhz;              // cpu0/cpufreq/cpuinfo_{min,max}_freq
  SysFact cpuinfo_mhz;                // /proc/cpuinfo "cpu MHz" of processor 0
  SysFact boost;                      // "on"/"off": cpufreq/boost, or intel_pstate/no_turbo inverted
  SysFact load_average;               // /proc/loadavg: "1 min, 5 min, 15 min"
  std::optional<double> load_1min;
  // aarch64: every processor's MIDR fields from /proc/cpuinfo (empty on x86). Where cpuinfo gives no model
  // name (arm64 kernels print none), model_name is the decoded name and vendor the implementer's.
  std::vector<ArmMidr> arm_cores;
  std::vector<std::string> notes;  // what could not be read, and why

  bool is_intel() const { return vendor == "GenuineIntel"; }
  nlohmann::json to_json() const;
};

// Reads /proc/cpuinfo, /proc/loadavg, /sys/devices/system/cpu/{cpu0/cache,cpu0/cpufreq,cpufreq,smt},
// /proc/sys/kernel/* under `root`
// (fixture trees in tests). With root "/", the kernel string comes from uname().
MachineInfo read_machine_info(const std::filesystem::path& root = "/");

// libpfm4's version (pfm_get_version), "major.minor".
std::string libpfm_version();

// /proc/sys/kernel/perf_event_paranoid under root; empty when unreadable.
std::optional<int> read_perf_event_paranoid(const std::filesystem::path& root = "/");

// What a paranoid level allows, in one line ("2: user-space measurement of own processes only").
std::string describe_perf_event_paranoid(int level);

}  // namespace bap
