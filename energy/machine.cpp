#include "energy/machine.h"

#include <sys/utsname.h>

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
    if (key == "physical id") physical_id = value;
    if (key == "core id") cores.insert({physical_id, value});
    if (!first) continue;
    if (key == "vendor_id") m.vendor = value;
    else if (key == "model name") m.model_name = value;
    else if (key == "cpu family") m.family = to_int(value);
    else if (key == "model") m.model = to_int(value);
    else if (key == "stepping") m.stepping = to_int(value);
    else if (key == "cache size") m.cpuinfo_cache_bytes = parse_size(value);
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
  if (!cores.empty()) m.physical_cores = static_cast<int>(cores.size());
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

MachineInfo probe_machine(const std::filesystem::path& root) {
  MachineInfo m;
  read_cpuinfo(root, m);
  read_caches(root, m);
  read_kernel(root, m);
  m.perf_event_paranoid = read_perf_event_paranoid(root);
  if (!m.perf_event_paranoid) m.notes.push_back("perf_event_paranoid unreadable");
  return m;
}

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
            {"hypervisor", hypervisor},
            {"tsc_flags", tsc_flags}}},
          {"caches", caches_json},
          {"cpuinfo_cache_bytes", opt(cpuinfo_cache_bytes)},
          {"kernel", kernel},
          {"perf_event_paranoid", opt(perf_event_paranoid)},
          {"notes", notes}};
}

}  // namespace bap
