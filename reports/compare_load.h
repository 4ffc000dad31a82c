#pragma once
// A stored `tables` run as `bapbench compare` reads it: machine.json, then each result folder's samples.csv
// (or, for runs made before samples.csv existed, table2.csv's medians). Loading only: judging is compare.cpp's,
// formatting compare_format.cpp's.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap::report::compare_load {

inline constexpr const char* kTscMeasure = "decode_tsc_ticks_per_frame";

inline bool is_tsc_measure(const std::string& m) { return m == kTscMeasure || m == "probe_tsc_ticks_per_pass"; }

struct CellKey {
  std::string clip, codec, measure;
  auto operator<=>(const CellKey&) const = default;
};

struct CellData {
  std::string unit, meter;
  std::vector<double> samples;    // per repetition, per frame; empty for a median-only (old) run
  std::optional<double> median;   // of the samples, or table2.csv's figure
  std::vector<int> rounds;        // per sample, from samples.csv's `round` column; empty when it has none
  // The machine's state over each sample's interval, by samples.csv column (steal_pct, load_1min, ...): the
  // values of the rows that hold one. Empty for a run made before samples.csv recorded the state.
  std::map<std::string, std::vector<double>> state;
};

struct Folder {
  bool has_samples = false;
  bool has_state = false;         // samples.csv has the machine-state columns
  std::vector<CellKey> order;     // first appearance
  std::map<CellKey, CellData> cells;
  std::map<std::string, std::string> motion_of;            // clip -> motion (table2.csv)
  std::map<std::string, std::map<std::string, std::string>> qcp;  // clip -> <prefix>_settings column -> value
};

// Table 2's <prefix>_settings columns: what each row's rule chose (a QCP, a bound). A run whose choice
// changed times another stream, which compare notes beside that stream's cells.
inline constexpr const char* kSettingsSuffix = "_settings";

struct Run {
  std::filesystem::path dir;
  nlohmann::json machine_state;  // machine.json's, as recorded (null: a run made before it was)
  std::string cpu, commit;
  std::optional<double> tsc_hz;
  std::vector<std::string> folders;
  std::map<std::string, Folder> folder;
  std::map<std::string, nlohmann::json> data;  // clip -> its machine.json data entry
};

// Reads one run folder. Throws UsageError when it is not a `tables` folder, InputError on malformed files.
Run load_run(const std::filesystem::path& dir);

}  // namespace bap::report::compare_load
