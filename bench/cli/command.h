#pragma once
// Every bench/cli/cmd_*.cpp registers one `bapbench` subcommand with a static Registration.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <functional>
#include <string>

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

// CLI::ExistingFile / ExistingDirectory without the ":FILE" / ":DIR" they add to --help (the
// option's type name says it already).
inline CLI::Validator existing_file() {
  CLI::Validator v = CLI::ExistingFile;
  v.description("");
  return v;
}
inline CLI::Validator existing_dir() {
  CLI::Validator v = CLI::ExistingDirectory;
  v.description("");
  return v;
}

// The command line as typed ("bapbench tables --out x"), for reports.
const std::string& command_line();

// Set by the callback for commands whose result is a pass/fail check (exit code 1 on fail).
void set_exit_code(int code);

}  // namespace bap::cli
