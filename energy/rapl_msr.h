#pragma once
// RAPL through model-specific registers: Intel (0x606 units, 0x611 package, 0x639 PP0, 0x641 PP1,
// 0x619 DRAM) and AMD family 17h and later (0xC0010299 units, 0xC001029A core, 0xC001029B package).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace bap {

// The unit register's fields (the same layout on Intel 0x606 and AMD 0xC0010299):
// bits 3:0 power unit 1/2^PU W, bits 12:8 energy status unit 1/2^ESU J, bits 19:16 time unit 1/2^TU s.
struct RaplUnits {
  unsigned power_bits = 0, energy_bits = 0, time_bits = 0;
  double watts_per_unit = 0, joules_per_unit = 0, seconds_per_unit = 0;
};
RaplUnits decode_rapl_units(std::uint64_t unit_register);

struct MsrDomain {
  std::string name;        // "package-0", "package-0:core", "package-0:uncore", "package-0:dram", "cpu0:core"
  std::uint32_t address = 0;
  double fixed_joules_per_unit = 0;  // non-zero where the part ignores the unit register (Intel server DRAM: 2^-16 J)
};
struct MsrLayout {
  std::string vendor;      // "intel" / "amd"
  std::uint32_t unit_register = 0;
  std::vector<MsrDomain> domains;
};
// Empty (with why_not) for vendors or families without RAPL MSRs (AMD before family 17h).
// `model` picks the Intel server parts whose DRAM domain counts in fixed 15.3 µJ units.
std::optional<MsrLayout> rapl_msr_layout(const std::string& vendor_id, int family, int model, int cpu,
                                         std::string& why_not);

// Energy status registers count in bits 31:0 and wrap at 2^32.
inline constexpr std::uint64_t kMsrEnergyModulus = std::uint64_t{1} << 32;
inline std::uint64_t msr_energy_count(std::uint64_t register_value) { return register_value & 0xFFFFFFFFu; }

// Reads one register; empty with errno in `err` on failure.
class MsrAccess {
 public:
  virtual ~MsrAccess() = default;
  virtual std::optional<std::uint64_t> read(std::uint32_t address, int& err) const = 0;
  virtual std::string describe() const = 0;  // "/dev/cpu/0/msr" or the fixture file
};

// <root>/dev/cpu/<cpu>/msr via pread; null with why_not (module not loaded, EACCES, ...).
std::unique_ptr<MsrAccess> open_msr_device(const std::filesystem::path& root, int cpu, std::string& why_not);

// Register values recorded to a JSON file: {"registers": {"0x606": ["0xA0E03"], "0x611": ["0x10", "0x20"]}}.
// Successive reads of a register return its successive values; the last one repeats. EIO for absent registers.
// Throws InputError for a malformed file.
class RecordedMsr final : public MsrAccess {
 public:
  static std::shared_ptr<RecordedMsr> load(const std::filesystem::path& file);
  std::optional<std::uint64_t> read(std::uint32_t address, int& err) const override;
  std::string describe() const override { return "recorded:" + source_; }
  // Starts every register's sequence again (opening a reader probes each register once).
  void rewind() const { next_.clear(); }

 private:
  std::string source_;
  std::map<std::uint32_t, std::vector<std::uint64_t>> values_;
  mutable std::map<std::uint32_t, std::size_t> next_;
};

}  // namespace bap
