// No function in bench/ or reports/ is longer than 120 lines (scripts/function-lengths), and the checker
// itself sees what it claims to: a function one line over, lambdas with their function, braces in
// strings and comments left alone.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "shell_command.h"

namespace {
namespace fs = std::filesystem;
const fs::path kRoot = BAPBENCH_SOURCE_DIR;

std::string checker() { return "python3 " + bap::test::shell_quote((kRoot / "scripts" / "function-lengths").string()); }

// A function whose body spans `lines` lines from its opening brace to its closing one.
std::string function_of(const std::string& name, int lines, const std::string& inner = "") {
  std::string s = "int " + name + "(int x) {\n" + inner;
  int used = 1 + static_cast<int>(std::count(inner.begin(), inner.end(), '\n'));
  for (; used < lines - 1; ++used) s += "  x += 1;\n";
  return s + "  return x; }\n";
}

}  // namespace

TEST_CASE("function lengths: no function in bench/ or reports/ is longer than 120 lines") {
  const auto r = bap::test::run_command(checker() + " --max 120 " + bap::test::shell_quote((kRoot / "bench").string()) +
                                        " " + bap::test::shell_quote((kRoot / "reports").string()) + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.empty());
}

TEST_CASE("function lengths: the checker counts from brace to brace, lambdas inside, strings and comments aside") {
  const fs::path dir = fs::temp_directory_path() / ("bap-function-lengths-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "sample.cpp");
    f << "namespace n {\nstruct S { int a{1}; };\n";
    f << function_of("just_fits", 120);
    f << function_of("one_over", 121);
    // A lambda's body is its function's: 60 lines of it make this 121 lines long.
    std::string lambda = "  auto f = [&](int y) {\n";
    for (int i = 0; i < 58; ++i) lambda += "    y += 1;\n";
    lambda += "    return y; };\n";
    f << function_of("with_lambda", 121, lambda);
    // Braces in a string, a character and a comment open nothing.
    f << function_of("quoted", 10, "  const char* s = \"{{{\"; char c = '{'; // {\n  /* { */\n");
    f << "Widget::Widget(int v) : v_{v}, w_(v) {\n" << std::string(130, '\n') << "}\n";  // 132 lines
    f << "}  // namespace n\n";
  }
  const auto r = bap::test::run_command(checker() + " --max 120 --top 10 " +
                                        bap::test::shell_quote((dir / "sample.cpp").string()) + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("132 lines: Widget::Widget (longer than 120") != std::string::npos);
  CHECK(r.out.find("121 lines: one_over (longer than 120") != std::string::npos);
  CHECK(r.out.find("121 lines: with_lambda (longer than 120") != std::string::npos);
  CHECK(r.out.find(": 120 lines: just_fits\n") != std::string::npos);
  CHECK(r.out.find("just_fits (longer") == std::string::npos);
  CHECK(r.out.find(": 10 lines: quoted\n") != std::string::npos);
  CHECK(r.out.find("lines: lambda") == std::string::npos);  // not a function of its own
  fs::remove_all(dir);
}
