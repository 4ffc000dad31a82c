#pragma once
// RAPL energy readers (powercap sysfs, perf power PMU, MSR) behind one Meter interface, and the
// automatic choice between them. Every path is taken under a root, so tests run on fixture trees.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "energy/measurement.h"
#include "energy/rapl_msr.h"
#include "energy/rapl_perf.h"

namespace bap {

enum class RaplSource { powercap, perf, msr };
std::string_view to_string(RaplSource source);
// "powercap" | "perf" | "msr"; throws UsageError otherwise.
RaplSource parse_rapl_source(std::string_view text);

struct RaplDomain {
  std::string name;              // "package-0", "package-0:core", "package-0:dram", "psys", "cpu0:core"
  std::string id;                // where it is read: "intel-rapl:0:0", "energy-cores@cpu0", "msr 0x639@cpu0"
  double joules_per_unit = 0;    // powercap 1e-6, MSR 2^-ESU, perf the event's scale
  std::uint64_t wrap_modulus = 0;  // the raw counter wraps to 0 at this value; 0 when it never does (perf: 64-bit)
  double max_power_w = 500;      // for the multiple-wrap warning (500 W when the hardware says nothing)
  bool max_power_known = false;
};

struct RaplSample {
  std::vector<std::optional<std::uint64_t>> raw;  // per domain; empty when that read failed
  std::uint64_t t_ns = 0;                         // steady_clock
};

// Wrap-aware raw difference: end - start, or, when end < start, one wrap: end + (modulus - start).
// For powercap the modulus is max_energy_range_uj (the kernel's counter range; off by at most one tick).
std::uint64_t rapl_counter_delta(std::uint64_t start, std::uint64_t end, std::uint64_t wrap_modulus);
// Set when an interval of `seconds` is long enough that the counter could wrap more than once
// (range / max power), which one reading pair cannot detect.
std::optional<std::string> multiple_wrap_warning(const RaplDomain& domain, double seconds);

class RaplReader : public Meter {
 public:
  virtual RaplSource source() const = 0;
  const std::vector<RaplDomain>& domains() const { return domains_; }
  virtual RaplSample sample() const = 0;

  // Joules per domain between two samples; empty for a domain whose read failed in either.
  // Appends multiple-wrap warnings.
  std::vector<std::optional<double>> joules_between(const RaplSample& a, const RaplSample& b,
                                                    std::vector<std::string>* warnings = nullptr) const;
  // "rapl:powercap:intel-rapl:0 (package-0)": the Provenance detail of a domain's figure.
  std::string provenance_detail(std::size_t domain) const;

  std::string name() const override;  // "rapl:powercap"
  void start() override { first_ = sample(); }
  void stop() override { second_ = sample(); }
  // One "energy_<domain>" [J] per domain, measured by this source, or unavailable with the reason.
  std::vector<Measurement> read() const override;

  // Domains that were found but cannot be read (missing file, EIO, ...), with the reason.
  const std::vector<std::pair<std::string, std::string>>& skipped_domains() const { return skipped_; }

 protected:
  std::vector<RaplDomain> domains_;
  std::vector<std::pair<std::string, std::string>> skipped_;
  RaplSample first_, second_;
};

struct RaplOpen {
  std::unique_ptr<RaplReader> reader;  // null when the source is unusable here
  std::string why_not;                 // set when reader is null
};

// powercap: <root>/sys/class/powercap/intel-rapl:N[:M]/{name, energy_uj, max_energy_range_uj}.
RaplOpen open_powercap_reader(const std::filesystem::path& root = "/");
// perf power PMU: <root>/sys/bus/event_source/devices/power. With a root other than "/" and no
// opener, the fixture is parsed but no counter is opened.
RaplOpen open_perf_power_reader(const std::filesystem::path& root = "/", PerfPowerOpener opener = {});
// MSR: the vendor from <root>/proc/cpuinfo; registers through `msr`, or <root>/dev/cpu/<cpu>/msr when null.
RaplOpen open_msr_reader(const std::filesystem::path& root = "/", int cpu = 0, std::shared_ptr<MsrAccess> msr = {});

struct RaplOptions {
  std::filesystem::path root = "/";
  std::optional<RaplSource> force;   // only this source
  int msr_cpu = 0;
  PerfPowerOpener perf_opener;       // tests
  std::shared_ptr<MsrAccess> msr;    // tests: recorded register values
};

struct RaplSourceStatus {
  RaplSource source;
  bool available = false;
  std::string detail;  // the domains found, or why not
};

struct RaplSelection {
  std::unique_ptr<RaplReader> reader;     // the first usable source (powercap, perf, MSR), or null
  std::vector<RaplSourceStatus> tried;    // every source tried, in order
  std::string why_none() const;           // "powercap: ...; perf: ...; msr: ..." when reader is null
};
RaplSelection select_rapl(const RaplOptions& options = {});

}  // namespace bap
