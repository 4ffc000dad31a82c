#include "energy/machine.h"

#include <sys/utsname.h>

#include <perfmon/pfmlib.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <set>
#include <sstream>

#include "energy/impl/sysfs.h"

namespace bap {
namespace {
using energy_impl::parse_i64;
using energy_impl::read_small_file;
using energy_impl::under_root;

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

std::optional<int> to_int(const std::string& s) {
  auto v = parse_i64(s);
  if (!v || *v < -1000000 || *v > 1000000000) return std::nullopt;
  return static_cast<int>(*v);
}

// "32K" / "1024 KB" / "2M" -> bytes.
std::optional<std::uint64_t> parse_size(std::string s) {
  s = trim(s);
  std::size_t i = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  if (i == 0) return std::nullopt;
  auto n = energy_impl::parse_u64(s.substr(0, i));
  if (!n) return std::nullopt;
  std::string unit = trim(s.substr(i));
  std::uint64_t mult = 1;
  if (unit == "K" || unit == "KB" || unit == "kB") mult = 1024;
  else if (unit == "M" || unit == "MB") mult = 1024 * 1024;
  else if (!unit.empty()) return std::nullopt;
  return *n * mult;
}

void read_cpuinfo(const std::filesystem::path& root, MachineInfo& m) {
  auto path = under_root(root, "/proc/cpuinfo");
  auto f = read_small_file(path, 16 << 20);
  if (!f.ok()) {
    m.notes.push_back(path.string() + ": " + energy_impl::errno_text(f.error));
    return;
  }
  std::istringstream in(f.text);
  std::string line, physical_id = "0";
  std::set<std::string> packages;
  std::set<std::pair<std::string, std::string>> cores;
  bool first = true;
  int processors = 0;
  while (std::getline(in, line)) {
    auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (key == "processor") {
      if (processors > 0) first = false;
      ++processors;
    }
    if (key == "physical id") {
      physical_id = value;
      packages.insert(value);
    }
    if (key == "core id") cores.insert({physical_id, value});
    if (!first) continue;
    if (key == "vendor_id") m.vendor = value;
    else if (key == "model name") m.model_name = value;
    else if (key == "cpu family") m.family = to_int(value);
    else if (key == "model") m.model = to_int(value);
    else if (key == "stepping") m.stepping = to_int(value);
    else if (key == "cache size") m.cpuinfo_cache_bytes = parse_size(value);
    else if (key == "cpu MHz") {
      if (auto v = energy_impl::parse_double(value)) m.cpuinfo_mhz.number = *v;
      else m.cpuinfo_mhz.why = "cpu MHz '" + value + "' is not a number";
    }
    else if (key == "flags") {
      std::istringstream flags(value);
      std::string flag;
      while (flags >> flag) {
        if (flag == "hypervisor") m.hypervisor = true;
        if (flag == "tsc" || flag == "constant_tsc" || flag == "nonstop_tsc" || flag == "tsc_reliable" ||
            flag == "tsc_known_freq" || flag == "rdtscp")
          m.tsc_flags.push_back(flag);
      }
    }
  }
  m.logical_cpus = processors;
  m.arm_cores = parse_arm_midrs(f.text);
  if (!m.arm_cores.empty()) {
    // arm64 kernels print no "model name" (a 32-bit compat one says only "ARMv8 Processor rev N"): the MIDR
    // decoded is what names the CPU for merge, compare and the CPU energy profiles.
    if (m.vendor.empty()) m.vendor = m.arm_cores.front().implementer_name();
    if (m.model_name.empty() || m.model_name.starts_with("ARMv")) m.model_name = arm_cpu_name(m.arm_cores);
  }
  if (!cores.empty()) m.physical_cores = static_cast<int>(cores.size());
  if (!packages.empty()) m.sockets = static_cast<int>(packages.size());
  if (!m.cpuinfo_mhz.number && m.cpuinfo_mhz.why.empty()) m.cpuinfo_mhz.why = path.string() + " has no cpu MHz line";
  if (m.physical_cores && *m.physical_cores > 0)
    m.threads_per_core.number = static_cast<double>(processors) / *m.physical_cores;
  else
    m.threads_per_core.why = path.string() + " has no core id lines";
}

std::string why_unreadable(const std::filesystem::path& p, int err) {
  return err == ENOENT ? p.string() + " absent" : p.string() + ": " + energy_impl::errno_text(err);
}

SysFact text_fact(const std::filesystem::path& p) {
  SysFact f;
  auto t = read_small_file(p, 4096);
  if (!t.ok()) f.why = why_unreadable(p, t.error);
  else if (t.text.empty()) f.why = p.string() + " is empty";
  else f.text = t.text;
  return f;
}

// A frequency file in kHz, as MHz.
SysFact khz_fact(const std::filesystem::path& p) {
  SysFact f = text_fact(p);
  if (!f.text) return f;
  if (auto v = energy_impl::parse_u64(*f.text); v && *v > 0) f.number = static_cast<double>(*v) / 1000.0;
  else f.why = p.string() + ": '" + *f.text + "' is not a frequency in kHz";
  f.text.reset();
  return f;
}

void read_cpufreq(const std::filesystem::path& root, MachineInfo& m) {
  const auto cpu = under_root(root, "/sys/devices/system/cpu");
  const auto freq = cpu / "cpu0" / "cpufreq";
  std::error_code ec;
  if (!std::filesystem::is_directory(freq, ec)) {
    // Most VMs: no cpufreq driver, so every frequency fact says why.
    const std::string why = freq.string() + " absent (no cpufreq driver: a VM, or frequency scaling off)";
    for (SysFact* f : {&m.governor, &m.scaling_driver, &m.min_mhz, &m.max_mhz, &m.current_mhz, &m.hw_min_mhz,
                       &m.hw_max_mhz})
      f->why = why;
  } else {
    m.governor = text_fact(freq / "scaling_governor");
    m.scaling_driver = text_fact(freq / "scaling_driver");
    m.min_mhz = khz_fact(freq / "scaling_min_freq");
    m.max_mhz = khz_fact(freq / "scaling_max_freq");
    m.current_mhz = khz_fact(freq / "scaling_cur_freq");
    m.hw_min_mhz = khz_fact(freq / "cpuinfo_min_freq");
    m.hw_max_mhz = khz_fact(freq / "cpuinfo_max_freq");
  }
  // Boost: acpi-cpufreq and amd-pstate expose cpufreq/boost (1 = on); intel_pstate exposes no_turbo (1 = off).
  SysFact boost = text_fact(cpu / "cpufreq" / "boost");
  SysFact no_turbo = text_fact(cpu / "intel_pstate" / "no_turbo");
  if (boost.text && (*boost.text == "0" || *boost.text == "1")) {
    m.boost.text = *boost.text == "1" ? "on (cpufreq/boost)" : "off (cpufreq/boost)";
  } else if (no_turbo.text && (*no_turbo.text == "0" || *no_turbo.text == "1")) {
    m.boost.text = *no_turbo.text == "0" ? "on (intel_pstate/no_turbo = 0)" : "off (intel_pstate/no_turbo = 1)";
  } else {
    m.boost.why = (boost.text ? "cpufreq/boost reads '" + *boost.text + "'" : boost.why) + "; " +
                  (no_turbo.text ? "intel_pstate/no_turbo reads '" + *no_turbo.text + "'" : no_turbo.why);
  }
  m.smt_active = text_fact(cpu / "smt" / "active");
  m.smt_control = text_fact(cpu / "smt" / "control");
}

void read_loadavg(const std::filesystem::path& root, MachineInfo& m) {
  const auto p = under_root(root, "/proc/loadavg");
  m.load_average = text_fact(p);
  if (!m.load_average.text) return;
  std::istringstream in(*m.load_average.text);
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  auto a = energy_impl::parse_double(one), b = energy_impl::parse_double(five), c = energy_impl::parse_double(fifteen);
  if (!a || !b || !c) {
    m.load_average.why = p.string() + ": '" + *m.load_average.text + "' is not three load averages";
    m.load_average.text.reset();
    return;
  }
  m.load_1min = *a;
  m.load_average.text = one + " " + five + " " + fifteen;
}

void read_caches(const std::filesystem::path& root, MachineInfo& m) {
  auto dir = under_root(root, "/sys/devices/system/cpu/cpu0/cache");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    m.notes.push_back(dir.string() + " absent: cache sizes from /proc/cpuinfo only");
    return;
  }
  for (int i = 0; i < 16; ++i) {
    auto idx = dir / ("index" + std::to_string(i));
    if (!std::filesystem::is_directory(idx, ec)) break;
    CacheLevel c;
    auto level = read_small_file(idx / "level");
    auto size = read_small_file(idx / "size");
    if (!level.ok() || !size.ok()) continue;
    c.level = to_int(level.text).value_or(0);
    c.type = read_small_file(idx / "type").text;
    c.size_bytes = parse_size(size.text).value_or(0);
    c.shared_cpus = read_small_file(idx / "shared_cpu_list").text;
    if (c.level > 0 && c.size_bytes > 0) m.caches.push_back(c);
  }
}

void read_kernel(const std::filesystem::path& root, MachineInfo& m) {
  if (root == "/") {
    utsname u{};
    if (::uname(&u) == 0) {
      m.kernel = std::string(u.sysname) + " " + u.release + " " + u.version + " " + u.machine;
      return;
    }
  }
  auto type = read_small_file(under_root(root, "/proc/sys/kernel/ostype"));
  auto release = read_small_file(under_root(root, "/proc/sys/kernel/osrelease"));
  auto version = read_small_file(under_root(root, "/proc/sys/kernel/version"));
  if (release.ok())
    m.kernel = (type.ok() ? type.text : std::string("Linux")) + " " + release.text + (version.ok() ? " " + version.text : "");
  else
    m.notes.push_back("kernel release unreadable under " + root.string());
}
}  // namespace

std::optional<int> read_perf_event_paranoid(const std::filesystem::path& root) {
  auto f = read_small_file(under_root(root, "/proc/sys/kernel/perf_event_paranoid"));
  if (!f.ok()) return std::nullopt;
  return to_int(f.text);
}

std::string describe_perf_event_paranoid(int level) {
  if (level >= 3) return std::to_string(level) + ": perf_event_open is disabled for unprivileged users";
  if (level == 2) return "2: user-space measurement of own processes only (no kernel, no CPU-wide events)";
  if (level == 1) return "1: own processes, user and kernel; no CPU-wide events";
  if (level == 0) return "0: CPU-wide events allowed (no raw tracepoints)";
  return std::to_string(level) + ": no restrictions";
}

nlohmann::json SysFact::to_json() const {
  if (number) return *number;
  if (text) return *text;
  return "unavailable: " + (why.empty() ? std::string("not read") : why);
}

std::string libpfm_version() {
  const int v = pfm_get_version();
  return std::to_string(PFM_MAJ_VERSION(v)) + "." + std::to_string(PFM_MIN_VERSION(v));
}

MachineInfo read_machine_info(const std::filesystem::path& root) {
  MachineInfo m;
  read_cpuinfo(root, m);
  read_caches(root, m);
  read_kernel(root, m);
  read_cpufreq(root, m);
  read_loadavg(root, m);
  m.perf_event_paranoid = read_perf_event_paranoid(root);
  if (!m.perf_event_paranoid) m.notes.push_back("perf_event_paranoid unreadable");
  return m;
}

namespace {
// null on x86; otherwise the first core's fields, the whole CPU's code ("0x41/0xd05 r2p0 x4 + ...") and every
// distinct part.
nlohmann::json arm_midr_json(const std::vector<ArmMidr>& cores) {
  if (cores.empty()) return nullptr;
  nlohmann::json parts = nlohmann::json::array();
  std::string code;
  std::vector<std::string> seen;
  for (const auto& c : cores) {
    const std::string k = c.code();
    int n = 0;
    for (const auto& d : cores) n += d.code() == k;
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) continue;
    seen.push_back(k);
    code += (code.empty() ? "" : " + ") + k + " x" + std::to_string(n);
    parts.push_back({{"implementer", fmt::format("{:#04x}", c.implementer)},
                     {"part", fmt::format("{:#05x}", c.part)},
                     {"variant", c.variant ? nlohmann::json(*c.variant) : nlohmann::json(nullptr)},
                     {"revision", c.revision ? nlohmann::json(*c.revision) : nlohmann::json(nullptr)},
                     {"name", c.name()},
                     {"cores", n},
                     {"libpfm_pmu", c.libpfm_pmu().empty() ? nlohmann::json(nullptr) : nlohmann::json(c.libpfm_pmu())}});
  }
  return {{"code", code}, {"name", arm_cpu_name(cores)}, {"parts", parts}};
}
}  // namespace

nlohmann::json MachineInfo::to_json() const {
  using nlohmann::json;
  auto opt = [](const auto& o) -> json { return o ? json(*o) : json(nullptr); };
  json caches_json = json::array();
  for (const auto& c : caches)
    caches_json.push_back({{"level", c.level}, {"type", c.type}, {"size_bytes", c.size_bytes}, {"shared_cpus", c.shared_cpus}});
  return {{"cpu",
           {{"vendor", vendor},
            {"model_name", model_name},
            {"family", opt(family)},
            {"model", opt(model)},
            {"stepping", opt(stepping)},
            {"logical_cpus", logical_cpus},
            {"physical_cores", opt(physical_cores)},
            {"sockets", opt(sockets)},
            {"threads_per_core", threads_per_core.to_json()},
            {"smt_active", smt_active.to_json()},
            {"smt_control", smt_control.to_json()},
            {"hypervisor", hypervisor},
            {"tsc_flags", tsc_flags},
            {"midr", arm_midr_json(arm_cores)}}},
          {"frequency",
           {{"governor", governor.to_json()},
            {"scaling_driver", scaling_driver.to_json()},
            {"min_mhz", min_mhz.to_json()},
            {"max_mhz", max_mhz.to_json()},
            {"current_mhz", current_mhz.to_json()},
            {"hardware_min_mhz", hw_min_mhz.to_json()},
            {"hardware_max_mhz", hw_max_mhz.to_json()},
            {"cpuinfo_mhz", cpuinfo_mhz.to_json()},
            {"boost", boost.to_json()}}},
          {"load_average", load_average.to_json()},
          {"caches", caches_json},
          {"cpuinfo_cache_bytes", opt(cpuinfo_cache_bytes)},
          {"kernel", kernel},
          {"perf_event_paranoid", opt(perf_event_paranoid)},
          {"notes", notes}};
}

}  // namespace bap
