#pragma once
// hwmon energy and power sensors: <sysfs>/class/hwmon/hwmon*/{name, energyN_input (µJ), powerN_input and
// powerN_average (µW), *_label}. AMD's amd_energy, Ampere's smpro, NVIDIA Grace's power telemetry
// (ACPI power meter). An energy counter is read before and after, like RAPL; a power sensor is sampled
// and integrated, and says so.
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "energy/energy_window.h"
#include "energy/impl/poller.h"

namespace bap {

enum class HwmonKind { energy, power };

struct HwmonChannel {
  std::string device;     // "hwmon3"
  std::string chip;       // its name file: "amd_energy", "power_meter", "smpro"
  std::string attribute;  // "energy1_input", "power1_average"
  std::string label;      // the _label file (or power_meter's power1_oem_info), else the attribute
  HwmonKind kind = HwmonKind::energy;
  std::filesystem::path path;
  // Sensor update or averaging interval where the chip says (update_interval, powerN_average_interval), s.
  std::optional<double> interval_s;
  std::string id() const;    // "hwmon:amd_energy@hwmon1:energy3_input (Esocket0)"
  std::string unit() const;  // "µJ counter" / "µW"
};

struct HwmonScan {
  std::vector<HwmonChannel> channels;
  std::vector<std::string> skipped;  // "hwmon2 (nvme): no energy or power attributes"
  std::string why_none;              // set when channels is empty
};
// Every energy and power channel under <sysfs_root>/class/hwmon.
HwmonScan scan_hwmon(const std::filesystem::path& sysfs_root = "/sys");

// The channel's reading: J for a counter, W for a power sensor; empty with why.
std::optional<double> read_hwmon(const HwmonChannel& c, std::string* why = nullptr);

// The channels that make one whole-machine figure when summed: per chip, its "module" channels (Grace:
// module = CPU + SysIO + memory), else its socket/package ones (amd_energy's Esocket*, not Ecore*), else all;
// from the first chip that has energy counters, else the first with power sensors.
std::vector<HwmonChannel> hwmon_total_channels(const std::vector<HwmonChannel>& channels);

// A WindowMeter summing `channels`: counters before/after (a counter that went backwards is a reset:
// no figure), power sensors sampled every `period` (default: the sensor's interval, else 50 ms) and
// integrated by the trapezoid rule.
class HwmonMeter final : public WindowMeter {
 public:
  explicit HwmonMeter(std::vector<HwmonChannel> channels, std::optional<std::chrono::nanoseconds> period = {});
  std::string name() const override { return "hwmon"; }
  std::string source() const override;
  void begin() override;
  WindowReading end() override;
  const std::vector<HwmonChannel>& channels() const { return channels_; }

 private:
  std::vector<HwmonChannel> channels_;
  std::vector<std::optional<double>> start_;  // counters' start readings
  std::vector<std::unique_ptr<energy_impl::Poller>> pollers_;  // power sensors'
  std::vector<std::chrono::nanoseconds> periods_;
  std::uint64_t t0_ns_ = 0;
};

}  // namespace bap
