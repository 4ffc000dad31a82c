#include "reports/machine_report.h"

#include <cstdio>
#include <cstdlib>
#include <span>
#include <ctime>
#include <fstream>

#include <fmt/format.h>

#include "base/atomic_file.h"
#include "base/spawn.h"
#include "base/checksum.h"
#include "base/error.h"
#include "energy/clock.h"
#include "energy/machine.h"

#if __has_include(<xxhash.h>)
#include <xxhash.h>
#endif
#if __has_include(<CLI/Version.hpp>)
#include <CLI/Version.hpp>
#endif

namespace bap::report {

std::string git_commit(const std::string& source_dir) {
  std::string head = capture_output({"git", "-C", source_dir, "rev-parse", "HEAD"});
  if (head.empty()) return "unknown";
  std::string dirty = capture_output({"git", "-C", source_dir, "status", "--porcelain", "--untracked-files=no"});
  return dirty.empty() ? head : head + "-dirty";
}

std::string utc_now_iso8601() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json library_versions(const std::vector<std::pair<std::string, std::string>>& codec_libraries) {
  nlohmann::json v;
  v["fmt"] = fmt::format("{}.{}.{} (header)", FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100);
  v["nlohmann_json"] = fmt::format("{}.{}.{} (header)", NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                   NLOHMANN_JSON_VERSION_PATCH);
  v["libpfm4"] = libpfm_version() + " (runtime)";
#ifdef XXH_VERSION_MAJOR
  v["xxhash"] = fmt::format("{}.{}.{} (header)", XXH_VERSION_MAJOR, XXH_VERSION_MINOR, XXH_VERSION_RELEASE);
#else
  v["xxhash"] = "unavailable: xxhash.h not found at build time";
#endif
#ifdef CLI11_VERSION
  v["cli11"] = std::string(CLI11_VERSION) + " (header)";
#else
  v["cli11"] = "unavailable: CLI/Version.hpp not found at build time";
#endif
  for (const auto& [name, version] : codec_libraries) v[name] = version;
  return v;
}

nlohmann::json profile_record(const std::filesystem::path& file) {
  const std::string text = read_text_file(file, 1 << 20);
  nlohmann::json values;
  try {
    values = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError::whole_file(file.string(), std::string("not valid JSON: ") + e.what());
  }
  return {{"file", file.string()},
          {"xxh64", fmt::format("{:016x}", hash64(std::string_view(text)))},
          {"values", values}};
}

RunManifest machine_manifest(const BuildInfo& build, const RunOptions& options) {
  RunManifest m;
  m.machine = read_machine_info().to_json();
  if (tsc_supported()) {
    const auto& cal = tsc_calibration();
    m.tsc = {{"hz", cal.hz},
             {"source", tsc_is_x86()
                            ? "measured: rdtsc against steady_clock"
                            : fmt::format("cntfrq_el0 (arm generic timer cntvct_el0; {:.0f} Hz measured against steady_clock)",
                                          cal.measured_hz)}};
    if (cal.available && cal.hz > 0) m.tsc_hz = cal.hz;
    else m.tsc_unavailable = "unavailable: " + cal.why_unavailable;
  } else {
    m.tsc = {{"hz", nullptr}, {"source", "unavailable: no TSC or generic timer on this CPU"}};
    m.tsc_unavailable = "unavailable: no TSC or generic timer on this CPU";
  }
  m.build = {{"bapbench_version", build.version},
             {"compiler", build.compiler},
             {"cxx_flags", build.cxx_flags},
             {"libraries", library_versions(build.codec_libraries)},
             {"openmp_threads", build.openmp_threads > 0
                                    ? nlohmann::json(build.openmp_threads)
                                    : nlohmann::json("unavailable: not an OpenMP build")}};
  if (const char* omp = std::getenv("OMP_NUM_THREADS")) m.build["OMP_NUM_THREADS"] = omp;
  m.git_commit = build.commit.empty() ? git_commit(build.source_dir) : build.commit;
  m.date = utc_now_iso8601();
  for (const auto& [k, v] : options) m.options[k] = v;
  return m;
}

}  // namespace bap::report
