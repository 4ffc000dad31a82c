#pragma once
// Distributions across motions: per codec and frame rate, the median and p10/p90 of each figure over
// the clips of a (merged) `tables` run, read back from its table1.csv and table2.csv.
#include <filesystem>
#include <string>
#include <vector>

#include "reports/csv.h"

namespace bap::report {

// Percentile p in [0, 1] of sorted values, interpolating linearly between order statistics
// (Hyndman & Fan type 7, numpy's default). Empty input is a logic error.
double percentile_sorted(const std::vector<double>& sorted, double p);

struct Spread {
  std::size_t n = 0;
  double p10 = 0, median = 0, p90 = 0, min = 0, max = 0;
};
Spread spread_of(std::vector<double> values);  // n = 0 for no values

// One figure of one clip: codec is the stream label of table1/table2 (mpeg4, bai8, bai_packed, ...).
struct FigureValue {
  std::string folder, codec, metric, unit, clip, motion;
  double value = 0;
  std::string source;  // where it came from, as the tables' *_source columns say
};

// Every figure the distributions summarise, from one rate folder's table1.csv and table2.csv:
//   size_ratio (bytes / raw bytes), def_cm, max_error_cm (deterministic);
//   decode_cost_over_mpeg4 (Table 2's ratio of decode cost per frame, one meter and unit),
//   decode_energy_over_mpeg4 (only between figures of one kind);
//   wnic_energy_over_mpeg4_<link> (Table 1's modeled WNIC energies, eq. 10).
// Empty cells (unavailable) give no value; `missing` counts them per (codec, metric).
struct FolderFigures {
  std::vector<FigureValue> values;
  std::vector<std::tuple<std::string, std::string, std::size_t>> missing;  // codec, metric, clips without a value
};
FolderFigures folder_figures(const std::string& folder, const CsvTable& table1, const CsvTable& table2);

// distribution.csv: folder,codec,metric,unit,clips,missing,p10,median,p90,min,max,source
CsvTable distribution_table(const std::vector<FolderFigures>& folders);
// distribution_values.csv: folder,codec,metric,unit,clip,motion,value,source (the points behind it)
CsvTable distribution_values_table(const std::vector<FolderFigures>& folders);

// Renders one PNG and one SVG per folder and metric, `distribution_<folder>_<metric>.{png,svg}` in
// `dir`: each clip's value per codec, with the p10–p90 bar and the median. Runs gnuplot (argv, no
// shell); throws IoError when gnuplot is missing or fails. Returns the pictures' file names.
std::vector<std::string> plot_distributions(const std::filesystem::path& dir, const std::vector<FolderFigures>& folders);

}  // namespace bap::report
