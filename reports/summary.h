#pragma once
// summary.md: the three tables in Markdown, the pictures, and what changed between frame rates.
#include <string>
#include <vector>

#include "reports/study.h"

namespace bap::report {

struct SummaryRun {
  std::string folder;  // "fps33", "native"
  std::string title;   // "33 fps (the paper's setting)"
  std::vector<ClipStudy> clips;
  std::vector<std::string> pictures;  // relative paths of the PNGs written
};

// `meters` is one line per meter: available or not, and why. `plots_note`, when not empty, is a
// paragraph under "Figures" (e.g. why the pictures are missing). `state_note`, when not empty, is a
// paragraph after the first: the machine's state when the run started.
std::string summary_markdown(const std::vector<SummaryRun>& runs, const std::vector<std::string>& meters,
                             const std::string& command, const std::string& machine_line, double elapsed_s,
                             const std::string& plots_note = {}, const std::string& state_note = {});

}  // namespace bap::report
