#pragma once
// Table 1–3 and the figure grids as CSV, from ClipStudy rows.
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/csv.h"
#include "reports/study.h"

namespace bap::report {

CsvTable build_table1(const std::vector<ClipStudy>& clips);  // sizes, DEF, WNIC energy (eq. 10)
CsvTable build_table2(const std::vector<ClipStudy>& clips);  // equal-size comparison, decode cost
CsvTable build_table3(const std::vector<ClipStudy>& clips);  // compression time
// One row per timed repetition: clip,codec,measure,unit,meter,rep,value (decode values per frame,
// encode and search times per call).
CsvTable build_samples(const std::vector<ClipStudy>& clips);
// energy.json: per decode, the energy figure, its source, RAPL warnings and per-package-domain values.
nlohmann::json energy_json(const std::vector<ClipStudy>& clips);
CsvTable build_fig4(const ClipStudy& c);  // DEF over FDF × nd
CsvTable build_fig6(const ClipStudy& c);  // T over FDF × nd
CsvTable build_fig5(const ClipStudy& c);  // DEF against T, sweeping f

// Writes table1..3.csv, samples.csv and fig{4,5,6}_<motion>.csv into `dir` (each atomically).
void write_tables(const std::filesystem::path& dir, const std::vector<ClipStudy>& clips);

}  // namespace bap::report
