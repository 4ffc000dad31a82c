#pragma once
// The options every command that reads a motion shares: --asf, --source-fps, --fps, --frames, --levels,
// --length-unit.
#include <CLI/CLI.hpp>
#include <limits>
#include <optional>
#include <string>

#include "bench/cli/command.h"
#include "base/atomic_file.h"
#include "bench/cli/length_unit_arg.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"

namespace bap::cli {

// --frames and --levels checked as the command line is read.
inline CLI::Validator frames_check() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          (void)parse_frame_range(v, std::numeric_limits<Eigen::Index>::max() / 2);
        } catch (const UsageError& e) {
          return e.what();
        }
        return {};
      },
      "");
}
inline CLI::Validator levels_check() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        try {
          (void)LevelMap::parse(v);
        } catch (const UsageError& e) {
          return e.what();
        }
        return {};
      },
      "");
}

struct MotionArgs {
  std::string path;
  std::string asf;
  double source_fps = 120.0;
  double fps = 0;  // 0: keep the clip's rate
  std::string frames;
  std::string levels = "clamp:6";
  LengthUnitArg length_unit;

  // stdin_ok: `-` reads the motion from stdin (a BVH, or an AMC with --asf).
  void add(CLI::App& app, bool positional = true, bool stdin_ok = false) {
    if (positional)
      app.add_option("file", path, stdin_ok ? "motion file (.amc or .bvh; - reads stdin)" : "motion file (.amc or .bvh)")
          ->required()
          ->type_name("FILE")
          ->check(existing_file("FILE", stdin_ok));
    app.add_option("--asf", asf, "ASF skeleton (default: SS.asf beside SS_TT.amc)")->type_name("FILE")->check(existing_file("--asf"));
    app.add_option("--source-fps", source_fps, "capture rate of an AMC (it stores none; CMU: 120)")
        ->check(positive())
        ->capture_default_str();
    app.add_option("--fps", fps, "drop frames down to this rate (the paper used 33; 0 keeps the clip's rate)")
        ->check(non_negative());
    app.add_option("--frames", frames, "keep frames A:B (1-based, inclusive; after --fps)")->type_name("A:B")->check(frames_check());
    app.add_option("--levels", levels, "hierarchy depth → skeleton level: depth | clamp:K | scale:K")
        ->type_name("MODE")
        ->check(levels_check())
        ->capture_default_str();
    length_unit.add(app);
  }

  Motion load() const {
    ReadOptions opt;
    opt.fps = source_fps;
    opt.levels = LevelMap::parse(levels);
    length_unit.apply(opt, is_bvh_path(path), path);
    Motion m = path == "-" ? read_stdin(opt)
                           : read_motion(path, asf.empty() ? std::nullopt : std::optional<std::filesystem::path>(asf), opt);
    if (fps > 0 && fps != m.fps) m = resample(m, fps);
    if (!frames.empty()) {
      auto [a, b] = parse_frame_range(frames, m.frames());
      m = trim(m, a, b);
    }
    return m;
  }

 private:
  // A BVH (its text starts with HIERARCHY) or, with --asf, an AMC.
  Motion read_stdin(const ReadOptions& opt) const {
    const std::string text = read_stdin_text(opt.max_file_bytes);
    const auto start = text.find_first_not_of(" \t\r\n");
    if (start != std::string::npos && text.compare(start, 9, "HIERARCHY") == 0) {
      if (!asf.empty()) throw UsageError("--asf does not apply to a BVH motion (stdin)");
      return parse_bvh(text, "<stdin>", opt);
    }
    if (asf.empty()) throw UsageError("an AMC motion on stdin (-) needs its skeleton: pass --asf S.asf");
    return parse_amc(text, "<stdin>", read_asf(asf, opt), opt);
  }
};

}  // namespace bap::cli
