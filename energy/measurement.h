#pragma once
// Every figure the harness reports carries where it came from.
#include <optional>
#include <string>
#include <vector>

namespace bap {

struct Provenance {
  enum class Kind { measured, modeled, unavailable };
  Kind kind = Kind::unavailable;
  // measured: the meter and event ("perf:cycles", "rapl:powercap:package-0", "tsc");
  // modeled: the model and its parameters ("wnic:eq10 E_R=1425mJ/s E_S=177mJ/s B=128kbps");
  // unavailable: the reason ("perf:cycles not supported by this PMU/VM (ENOENT)").
  std::string detail;

  static Provenance measured(std::string meter) { return {Kind::measured, std::move(meter)}; }
  static Provenance modeled(std::string model) { return {Kind::modeled, std::move(model)}; }
  static Provenance unavailable(std::string why) { return {Kind::unavailable, std::move(why)}; }
  // "measured by perf:cycles" / "modeled by ..." / "unavailable: ..."; the text of every *_source column.
  std::string label() const;
  // The short code a CSV cell holds: kind and the meter or model's first word ("measured:perf:cycles",
  // "measured:tsc", "modeled:wnic:eq10", "unavailable:perf:cycles"); the legend file holds label().
  std::string code() const;
  bool available() const { return kind != Kind::unavailable; }
};

// The short code of a full "<kind>:<detail>" label (as Provenance::code() does for a Provenance).
std::string provenance_code(const std::string& label);

struct Measurement {
  std::string name;             // "cycles", "instructions", "energy_package"
  std::optional<double> value;  // empty exactly when provenance is unavailable
  std::string unit;             // "cycles", "J", "ns", "mJ"
  Provenance provenance;
  double running_fraction = 1.0;  // counters: time_running / time_enabled (1 when not multiplexed)

  static Measurement unavailable(std::string name, std::string unit, std::string why) {
    return {std::move(name), std::nullopt, std::move(unit), Provenance::unavailable(std::move(why)), 0.0};
  }
};

// A meter brackets an interval: start(), the work, stop(), then read() the interval's figures.
class Meter {
 public:
  virtual ~Meter() = default;
  virtual std::string name() const = 0;
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual std::vector<Measurement> read() const = 0;
};

}  // namespace bap
