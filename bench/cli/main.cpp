// bapbench: one CLI, subcommands registered by bench/cli/cmd_*.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench/cli/build_info.h"
#include "bench/cli/codec_option_args.h"
#include "bench/cli/command.h"
#include "base/resources.h"
#include "base/error.h"

namespace bap::cli {
namespace {
struct Entry {
  std::string name, help;
  CommandSetup setup;
  int order;
};
std::vector<Entry>& entries() {
  static std::vector<Entry> e;
  return e;
}
int g_exit_code = kExitOk;
std::string g_command_line;
}  // namespace

const std::string& command_line() { return g_command_line; }

Registration::Registration(std::string name, std::string help, CommandSetup setup, int order) {
  entries().push_back({std::move(name), std::move(help), std::move(setup), order});
}
void set_exit_code(int code) { g_exit_code = code; }

}  // namespace bap::cli

int main(int argc, char** argv) {
  using namespace bap;
  cli::g_command_line = "bapbench";
  for (int i = 1; i < argc; ++i) cli::g_command_line += std::string(" ") + argv[i];
  CLI::App app{"bapbench " BAPBENCH_VERSION
               ": power-measurement benchmark harness for motion-capture codecs (BAP-Indexing vs MPEG-4-style)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("bapbench " BAPBENCH_VERSION) + ", commit " + cli::build_commit() +
                                        "\nresources: " + resource_root().string());
  app.footer(
      "Exit codes: 0 success; 1 a check failed (e.g. a profile regression); 2 usage error;\n"
      "            3 bad input (bapbench: <file>:<line or byte offset>: <reason>); 4 I/O failure;\n"
      "            5 cut short by --time-limit (what was done is written; the rest is listed as skipped).");
  auto& list = cli::entries();
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (auto& e : list) {
    CLI::App* sub = app.add_subcommand(e.name, e.help);
    e.setup(*sub);
  }
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    cli::CodecOptionArgs::join_flag_values(args);
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector last argument first
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line in the house style instead of CLI11's text and "Run with --help".
    std::string where;
    for (const CLI::App* sub = &app; sub;) {
      auto parsed = sub->get_subcommands();
      if (parsed.empty()) break;
      sub = parsed.front();
      where += sub->get_name() + " ";
    }
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    while (!what.empty() && what.back() == ' ') what.pop_back();
    fmt::print(stderr, "bapbench: {}{} (see bapbench {}--help)\n", where.empty() ? "" : where.substr(0, where.size() - 1) + ": ",
               what, where);
    return kExitUsage;
  } catch (const InputError& e) {
    fmt::print(stderr, "bapbench: {}\n", e.what());
    return kExitBadInput;
  } catch (const UsageError& e) {
    fmt::print(stderr, "bapbench: {}\n", e.what());
    return kExitUsage;
  } catch (const IoError& e) {
    fmt::print(stderr, "bapbench: {}\n", e.what());
    return kExitIo;
  } catch (const std::filesystem::filesystem_error& e) {
    // The file system refused (a folder that is a file, no permission): an I/O failure, exit 4.
    std::string path = e.path1().empty() ? std::string() : e.path1().string() + ": ";
    fmt::print(stderr, "bapbench: {}{}\n", path, e.code().message());
    return kExitIo;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bapbench: internal error: {}\n", e.what());
    return kExitFailure;
  }
  return cli::g_exit_code;
}
