#pragma once
// bapbench compare: decode costs of `tables` runs made on different machines, side by side.
#include <filesystem>
#include <string>
#include <vector>

#include "reports/csv.h"

namespace bap::report {

// Reads each run folder (machine.json + <fps folder>/table2.csv) and matches rows on folder, motion
// and codec. Throws UsageError when the runs used different data, a different commit or different QCPs.
CsvTable compare_runs(const std::vector<std::filesystem::path>& runs);

// A fixed-width rendering of the comparison for the terminal.
std::string compare_text(const CsvTable& t);

}  // namespace bap::report
