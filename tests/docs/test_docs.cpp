// The documentation stays usable: README.md short and for users, with the commands CI runs and every
// subcommand; every registered codec designed in docs/design.md; every relative link and anchor in
// README.md and docs/ resolving; no scratch paths.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_run.h"
#include "shell_command.h"

namespace fs = std::filesystem;
using bap::test::run_bapbench;

namespace {

const fs::path kRoot = BAPBENCH_SOURCE_DIR;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(line);
  }
  return out;
}

// README.md and every .md below docs/, sorted.
std::vector<fs::path> doc_files() {
  std::vector<fs::path> files{kRoot / "README.md"};
  if (fs::is_directory(kRoot / "docs"))
    for (const auto& e : fs::recursive_directory_iterator(kRoot / "docs"))
      if (e.is_regular_file() && e.path().extension() == ".md") files.push_back(e.path());
  std::sort(files.begin() + 1, files.end());
  return files;
}

// GitHub's heading anchor, for ASCII headings: lower case, spaces to '-', other punctuation dropped.
std::string slug(const std::string& heading) {
  std::string s;
  for (unsigned char c : heading) {
    if (std::isalnum(c))
      s += static_cast<char>(std::tolower(c));
    else if (c == ' ' || c == '-')
      s += '-';
    else if (c == '_')
      s += '_';
  }
  return s;
}

// The anchors a Markdown file defines (duplicates get -1, -2, ... as on GitHub); fenced code skipped.
std::set<std::string> anchors_of(const fs::path& file) {
  std::set<std::string> out;
  bool fenced = false;
  for (const auto& line : lines_of(read_text(file))) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || line.empty() || line[0] != '#') continue;
    const auto text = line.find_first_not_of('#');
    if (text == std::string::npos) continue;
    std::string base = slug(line.substr(text));
    while (!base.empty() && base.front() == '-') base.erase(0, 1);
    std::string a = base;
    for (int k = 1; out.count(a); ++k) a = base + "-" + std::to_string(k);
    out.insert(a);
  }
  return out;
}

struct Link {
  int line;
  std::string target;
  bool to_come;  // written "[text](target) (to come)": a page another change adds
};

// Markdown links outside fenced code and inline code spans.
std::vector<Link> links_of(const fs::path& file) {
  static const std::regex link(R"(\]\(([^)\s]+)\)( \(to come\))?)");
  std::vector<Link> out;
  bool fenced = false;
  int n = 0;
  for (const auto& raw : lines_of(read_text(file))) {
    ++n;
    if (raw.rfind("```", 0) == 0) fenced = !fenced;
    if (fenced) continue;
    std::string line;
    bool code = false;
    for (char c : raw) {
      if (c == '`') code = !code;
      else if (!code) line += c;
    }
    for (std::sregex_iterator it(line.begin(), line.end(), link), end; it != end; ++it)
      out.push_back({n, (*it)[1].str(), (*it)[2].matched});
  }
  return out;
}

}  // namespace

TEST_CASE("README.md is at most 300 lines and opens with the two commands as CI runs them") {
  const std::string readme = read_text(kRoot / "README.md");
  const auto lines = lines_of(readme);
  INFO("README.md has " << lines.size() << " lines");
  CHECK(lines.size() <= 300);
  // .ci/run calls command 2 as the README writes it.
  const std::string command1 = "./scripts/setup && ./build/bench/bapbench tables --plots --out out/tables";
  const std::string command2 = "./scripts/setup && ctest --test-dir build --output-on-failure -j2 -LE long";
  CHECK(std::find(lines.begin(), lines.begin() + std::min<std::size_t>(20, lines.size()), command1) !=
        lines.begin() + std::min<std::size_t>(20, lines.size()));
  CHECK(std::find(lines.begin(), lines.begin() + std::min<std::size_t>(20, lines.size()), command2) !=
        lines.begin() + std::min<std::size_t>(20, lines.size()));
  CHECK(read_text(kRoot / ".ci/run").find(command2) != std::string::npos);
}

TEST_CASE("every relative link and anchor in README.md and docs/ resolves") {
  int checked = 0;
  for (const auto& file : doc_files()) {
    for (const auto& l : links_of(file)) {
      if (l.target.rfind("http://", 0) == 0 || l.target.rfind("https://", 0) == 0 || l.target.rfind("mailto:", 0) == 0)
        continue;
      const auto hash = l.target.find('#');
      const std::string path = l.target.substr(0, hash);
      const std::string anchor = hash == std::string::npos ? "" : l.target.substr(hash + 1);
      const fs::path target = path.empty() ? file : (file.parent_path() / path).lexically_normal();
      INFO(fs::relative(file, kRoot).string() << ":" << l.line << ": link " << l.target);
      if (l.to_come) {  // a page another change is adding: checked once it lands and the marker goes
        CHECK(anchor.empty());
        continue;
      }
      REQUIRE(fs::exists(target));
      CHECK(fs::relative(target, kRoot).string().rfind("..", 0) != 0);
      if (!anchor.empty()) {
        REQUIRE(target.extension() == ".md");
        CHECK(anchors_of(target).count(anchor) == 1);
      }
      ++checked;
    }
  }
  CHECK(checked > 20);
}

TEST_CASE("no scratch paths in README.md or docs/") {
  for (const auto& file : doc_files()) {
    const auto lines = lines_of(read_text(file));
    for (std::size_t i = 0; i < lines.size(); ++i) {
      INFO(fs::relative(file, kRoot).string() << ":" << i + 1 << ": " << lines[i]);
      CHECK(lines[i].find("/tmp/") == std::string::npos);
    }
  }
}

TEST_CASE("the README's command table names every subcommand") {
  const auto help = run_bapbench("--help");
  REQUIRE(help.code == 0);
  // CLI11 lists subcommands under "Subcommands:", one per line, indented.
  const auto at = help.out.find("Subcommands:");
  REQUIRE(at != std::string::npos);
  std::vector<std::string> names;
  for (const auto& line : lines_of(help.out.substr(at))) {
    static const std::regex sub(R"(^  ([a-z][a-z0-9-]*)\s)");
    std::smatch m;
    if (std::regex_search(line, m, sub)) names.push_back(m[1]);
  }
  REQUIRE(names.size() >= 10);
  const std::string readme = read_text(kRoot / "README.md");
  for (const auto& n : names) {
    INFO("subcommand " << n);
    CHECK(readme.find("| `" + n) != std::string::npos);
  }
}

TEST_CASE("the codec tables of README.md and docs/design.md are the registry's (scripts/gen-docs)") {
  std::string bin = BAPBENCH_BINARY_DIR;  // += not +: GCC 12 -Warray-bounds misfires on literal + string
  bin += "/bench/bapbench";
  const auto r = bap::test::run_command("python3 " + (kRoot / "scripts" / "gen-docs").string() + " --check --bapbench " +
                                        bin + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 0);
  // And every registered codec is in them: a section the script could not find would fail above.
  const auto list = run_bapbench("codecs", bap::test::Stderr::discarded);
  REQUIRE(list.code == 0);
  static const std::regex heading(R"(^([a-z0-9-]+) \(\.[a-z0-9]+\): )");
  const std::string readme = read_text(kRoot / "README.md");
  std::size_t codecs = 0;
  for (const auto& line : lines_of(list.out)) {
    std::smatch m;
    if (!std::regex_search(line, m, heading)) continue;
    ++codecs;
    INFO("codec " << m[1]);
    CHECK(readme.find("| `" + std::string(m[1]) + "` |") != std::string::npos);
  }
  CHECK(codecs >= 10);
}
