#pragma once
// The battery fuel gauge: <sysfs>/class/power_supply/*/ with type "Battery". What a battery pays for is the
// whole machine (screen, memory, radio), so this is the meter of the paper's client. Readings, best first:
// energy_now (µWh); charge_counter or charge_now (µAh) × voltage_now (µV); power_now (µW); current_now (µA)
// × voltage_now. Only a discharging battery measures anything: on AC power it is unavailable, and says so.
// The readings move in steps every few seconds, so a window is read at the steps it sees (see
// docs/meters.md: the battery window method and its uncertainty).
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "energy/energy_window.h"
#include "energy/impl/poller.h"

namespace bap {

enum class BatteryReading { energy_now, charge_counter, charge_now, power_now, current_now };
std::string_view to_string(BatteryReading r);

struct Battery {
  std::string name;  // "BAT0", "battery"
  std::filesystem::path dir;
  std::string status;                     // "Discharging", "Charging", "Full", "Not charging", "Unknown"
  std::optional<BatteryReading> reading;  // the best one present and readable
  std::vector<std::string> present;       // every reading attribute found
  bool available = false;                 // discharging, with a reading
  std::string why;                        // why not, when !available
  std::string id() const;                 // "battery:BAT0 energy_now (µWh)"
  std::string unit() const;               // "µWh", "µAh × µV", "µW", "µA × µV"
  bool counter() const { return reading && (*reading == BatteryReading::energy_now || *reading == BatteryReading::charge_counter ||
                                            *reading == BatteryReading::charge_now); }
};

struct BatteryScan {
  std::vector<Battery> batteries;
  std::vector<std::string> mains_online;  // power supplies of type Mains/USB with online = 1
  std::string why_none;                   // set when no battery was found
  const Battery* first_available() const;
};
BatteryScan scan_batteries(const std::filesystem::path& sysfs_root = "/sys");

// One reading: counters in J (energy) or C (charge, with the voltage in aux, V); power readings in W.
std::optional<energy_impl::PolledValue> read_battery(const Battery& b, std::string* why = nullptr);
// The battery's status file now ("Discharging").
std::string read_battery_status(const Battery& b);

// A counter's series over a window, read at its steps: the first and last change seen give the power;
// its bound comes from the step size q and how late a step may be seen (the poll period), and the
// update period U sets how much of the window lies between those steps.
struct StepAnalysis {
  std::size_t changes = 0;   // readings that differed from the one before
  double step_J = 0;         // median step, as energy
  double update_s = 0;       // median time between changes
  double span_s = 0;         // first change to last change
  double span_J = 0;         // energy between them (positive: discharged)
  std::optional<double> power_W;
  std::string why;           // set when power_W is empty
};
// `poll_s`: the poller's period. `charge`: value is C and aux V (energy = −ΔC × mean V).
StepAnalysis analyse_steps(const std::vector<energy_impl::PolledValue>& series, bool charge);

class BatteryMeter final : public WindowMeter {
 public:
  // `poll`: how often the gauge is read during a window.
  BatteryMeter(Battery battery, std::chrono::nanoseconds poll);
  std::string name() const override { return "battery"; }
  std::string source() const override;
  void begin() override;
  WindowReading end() override;
  const Battery& battery() const { return battery_; }

 private:
  Battery battery_;
  std::chrono::nanoseconds poll_;
  energy_impl::Poller poller_;
  std::uint64_t t0_ns_ = 0;
  std::string status_begin_;
};

// The poll period for a window: window / 1000, between 5 ms and 100 ms.
std::chrono::nanoseconds battery_poll_period(std::chrono::nanoseconds window);

}  // namespace bap
