#pragma once
// The options every command that reads a motion shares: --asf, --source-fps, --fps, --frames, --levels,
// --length-unit.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "bench/cli/command.h"
#include "bench/cli/length_unit_arg.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"

namespace bap::cli {

struct MotionArgs {
  std::string path;
  std::string asf;
  double source_fps = 120.0;
  double fps = 0;  // 0: keep the clip's rate
  std::string frames;
  std::string levels = "clamp:6";
  LengthUnitArg length_unit;

  void add(CLI::App& app, bool positional = true) {
    if (positional) app.add_option("file", path, "motion file (.amc or .bvh)")->required()->type_name("FILE")->check(existing_file());
    app.add_option("--asf", asf, "ASF skeleton (default: SS.asf beside SS_TT.amc)")->type_name("FILE")->check(existing_file());
    app.add_option("--source-fps", source_fps, "capture rate of an AMC (it stores none; CMU: 120)")
        ->check(positive())
        ->capture_default_str();
    app.add_option("--fps", fps, "drop frames down to this rate (the paper used 33; 0 keeps the clip's rate)")
        ->check(non_negative());
    app.add_option("--frames", frames, "keep frames A:B (1-based, inclusive; after --fps)")->type_name("A:B");
    app.add_option("--levels", levels, "hierarchy depth → skeleton level: depth | clamp:K | scale:K")
        ->type_name("MODE")
        ->capture_default_str();
    length_unit.add(app);
  }

  Motion load() const {
    ReadOptions opt;
    opt.fps = source_fps;
    opt.levels = LevelMap::parse(levels);
    length_unit.apply(opt, is_bvh_path(path), path);
    Motion m = read_motion(path, asf.empty() ? std::nullopt : std::optional<std::filesystem::path>(asf), opt);
    if (fps > 0 && fps != m.fps) m = resample(m, fps);
    if (!frames.empty()) {
      auto [a, b] = parse_frame_range(frames, m.frames());
      m = trim(m, a, b);
    }
    return m;
  }
};

}  // namespace bap::cli
