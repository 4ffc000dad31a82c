#pragma once
// BAP-Indexing's rows of the study (codecs/study/study.h), for its registry entry.
#include <cstddef>
#include <vector>

#include "codecs/study/study.h"

namespace bap::bapindex {

// The nd step of the searched grid for n frames: at most max_nd_values values from nd_min.
int auto_nd_step(std::size_t n, int nd_min, int max_nd_values);

std::vector<StudyRow> study_rows();

}  // namespace bap::bapindex
