#pragma once
// The joint-error figures `encode --json` and `diff --json` print, under one set of names.
#include <nlohmann/json.hpp>

#include "codecs/motion/metrics.h"

namespace bap::bench {

inline nlohmann::json distortion_json(const Distortion& d) {
  return {{"metres_per_unit", d.metres_per_unit}, {"def_units", d.def},          {"def_cm", d.def_cm()},
          {"max_error_units", d.max_error},       {"max_error_cm", d.max_cm()}, {"p99_error_cm", d.p99_cm()},
          {"rms_error_cm", d.rms_cm()}};
}

}  // namespace bap::bench
