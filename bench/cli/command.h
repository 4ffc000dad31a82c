#pragma once
// Every bench/cli/cmd_*.cpp registers one `bapbench` subcommand with a static Registration.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "base/error.h"

namespace bap::cli {

// Configures the subcommand's options and sets its callback. The callback throws InputError,
// UsageError or IoError; main() prints `bapbench: <message>` and maps them to exit codes.
using CommandSetup = std::function<void(CLI::App& sub)>;

struct Registration {
  Registration(std::string name, std::string help, CommandSetup setup, int order = 100);
};

// Option checks with one-line messages ("--fps: -3 is negative"), instead of CLI::NonNegativeNumber's
// range text.
inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || d != d) return "'" + v + "' is not a number";
        if (d < 0) return v + " is negative (must be 0 or more)";
        return {};
      },
      "");
}
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || d != d) return "'" + v + "' is not a number";
        if (!(d > 0)) return v + " is not positive (must be more than 0)";
        return {};
      },
      "");
}

// Input paths, checked as the command line is read, before any work: a missing file or folder is an
// I/O failure (exit 4, "bapbench: X: no such file (--asf)"), not a usage error. `-` (stdin) passes
// where `stdin_ok`. They throw IoError, which CLI11 lets through to main().
inline CLI::Validator existing_file(std::string option, bool stdin_ok = false) {
  return CLI::Validator(
      [option, stdin_ok](std::string& v) -> std::string {
        if (stdin_ok && v == "-") return {};
        std::error_code ec;
        if (!std::filesystem::exists(v, ec)) throw IoError(v, "no such file (" + option + ")");
        if (std::filesystem::is_directory(v, ec)) throw IoError(v, "is a folder, not a file (" + option + ")");
        return {};
      },
      "");
}
inline CLI::Validator existing_dir(std::string option) {
  return CLI::Validator(
      [option](std::string& v) -> std::string {
        std::error_code ec;
        if (!std::filesystem::exists(v, ec)) throw IoError(v, "no such folder (" + option + ")");
        if (!std::filesystem::is_directory(v, ec)) throw IoError(v, "is a file, not a folder (" + option + ")");
        return {};
      },
      "");
}

// The command line as typed ("bapbench tables --out x"), for reports.
const std::string& command_line();

// Set by the callback for commands whose result is a pass/fail check (exit code 1 on fail).
void set_exit_code(int code);

}  // namespace bap::cli
