#include "reports/machine_report.h"

#include <ctime>
#include <fstream>

#include "codecs/common/atomic_file.h"
#include "codecs/common/spawn.h"
#include "energy/clock.h"
#include "energy/machine.h"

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

nlohmann::json machine_json(const BuildInfo& build) {
  nlohmann::json j;
  j["machine"] = probe_machine().to_json();
  if (tsc_supported()) {
    const auto& cal = tsc_calibration();
    j["tsc"] = {{"hz", cal.hz}, {"source", "measured: rdtsc against steady_clock"}};
  } else {
    j["tsc"] = {{"hz", nullptr}, {"source", "unavailable: no TSC on this CPU"}};
  }
  j["build"] = {{"bapbench_version", build.version}, {"compiler", build.compiler}, {"cxx_flags", build.cxx_flags}};
  j["git_commit"] = build.commit.empty() ? git_commit(build.source_dir) : build.commit;
  j["date"] = utc_now_iso8601();
  return j;
}

std::string results_commit(const std::filesystem::path& dir) {
  const auto f = dir / "machine.json";
  if (!std::filesystem::exists(f)) return {};
  try {
    auto j = nlohmann::json::parse(read_text_file(f, 1 << 24));
    return j.value("git_commit", std::string("unknown"));
  } catch (const std::exception&) {
    return "unreadable";
  }
}

}  // namespace bap::report
