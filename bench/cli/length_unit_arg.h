#pragma once
// --length-unit: the one option that states a BVH's length unit, for every command that reads a BVH
// (BVH files store none; without it the unit is assumed, and `info` says so).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "base/error.h"
#include "codecs/motion/io.h"

namespace bap::cli {

struct LengthUnitArg {
  std::string text;  // empty: not given

  void add(CLI::App& app) {
    app.add_option("--length-unit", text,
                   "a BVH's length unit: cm | mm | m | inch | metres per unit (BVH stores none; default: assumed "
                   "CMU's inches/0.45, as `info` says)")
        ->type_name("UNIT")
        ->check(CLI::Validator(
            [](std::string& v) -> std::string {
              try {
                (void)parse_length_unit(v);
              } catch (const UsageError& e) {
                return e.what();
              }
              return {};
            },
            ""));
  }
  bool given() const { return !text.empty(); }
  std::optional<LengthUnit> value() const {
    if (text.empty()) return std::nullopt;
    return parse_length_unit(text);
  }
  // For one file: an ASF states its own unit, so the option only applies to a BVH.
  void apply(ReadOptions& opt, bool bvh, const std::string& file) const {
    if (!given()) return;
    if (!bvh)
      throw UsageError("--length-unit applies to BVH files; " + file +
                       " takes its unit from the ASF's :units length");
    opt.bvh_length_unit = value();
  }
};

}  // namespace bap::cli
