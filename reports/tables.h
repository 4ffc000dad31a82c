#pragma once
// Table 1–3 and the figure grids as CSV, from ClipStudy rows.
#include <filesystem>
#include <map>
#include <string>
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
// "fdf=6 nd=135 bits=8 packed=false": a row's settings (Table 2's <prefix>_settings, summary.md).
std::string settings_text(const StudyStream& r);

// The figures' CSVs of one clip (Figs. 4–6: fig4_<motion>.csv, ...), by file name, from its rows' blocks.
std::map<std::string, CsvTable> build_figures(const ClipStudy& c);

// Writes table1..3.csv, samples.csv, energy.json and the figures' CSVs into `dir` (each atomically).
void write_tables(const std::filesystem::path& dir, const std::vector<ClipStudy>& clips);

}  // namespace bap::report
