// Pictures of the distributions across motions, drawn by gnuplot (spawned with an argv, no shell).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>

#include "base/atomic_file.h"
#include "base/error.h"
#include "reports/distribution.h"

extern char** environ;

namespace bap::report {
namespace fs = std::filesystem;

namespace {

// Runs argv[0] (looked up in PATH) with stdout to /dev/null; returns its exit status.
int spawn_wait(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    if (rc == ENOENT) throw IoError(args[0], "not found (scripts/setup installs gnuplot-nox; `merge --no-plots` skips the pictures)");
    throw IoError(args[0], std::strerror(rc));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw IoError(args[0], std::strerror(errno));
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string quoted(const std::string& s) {  // a gnuplot double-quoted string
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

std::vector<std::string> plot_distributions(const fs::path& dir, const std::vector<FolderFigures>& folders) {
  std::vector<std::string> pictures;
  for (const auto& f : folders) {
    // metric -> codec -> values, in first-seen order
    std::vector<std::string> metrics;
    std::map<std::string, std::vector<std::string>> codecs;
    std::map<std::pair<std::string, std::string>, std::vector<double>> values;
    std::map<std::string, std::string> units;
    std::string folder;
    for (const auto& x : f.values) {
      folder = x.folder;
      if (!codecs.count(x.metric)) metrics.push_back(x.metric);
      auto& cs = codecs[x.metric];
      if (std::find(cs.begin(), cs.end(), x.codec) == cs.end()) cs.push_back(x.codec);
      values[{x.metric, x.codec}].push_back(x.value);
      units[x.metric] = x.unit;
    }
    for (const auto& metric : metrics) {
      const std::string base = fmt::format("distribution_{}_{}", folder, metric);
      std::string data, xtics;
      double lo = INFINITY, hi = -INFINITY;
      const auto& cs = codecs[metric];
      for (std::size_t i = 0; i < cs.size(); ++i) {
        for (double v : values[{metric, cs[i]}]) {
          data += fmt::format("{} {:.9g}\n", i, v);
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        xtics += fmt::format("{}{} {}", i ? ", " : "", quoted(cs[i]), i);
      }
      data += "\n\n";
      for (std::size_t i = 0; i < cs.size(); ++i) {
        const Spread s = spread_of(values[{metric, cs[i]}]);
        data += fmt::format("{} {:.9g} {:.9g} {:.9g}\n", i, s.median, s.p10, s.p90);
      }
      const bool log = lo > 0 && hi / lo > 100;
      const fs::path dat = dir / ("." + base + ".dat"), gp = dir / ("." + base + ".gp");
      write_file_atomic(dat, data);
      for (const char* term : {"png", "svg"}) {
        const fs::path target = dir / (base + "." + term);
        const fs::path tmp = dir / fmt::format(".{}.{}.tmp.{}", base, term, ::getpid());
        std::string script = fmt::format(
            "set terminal {} noenhanced size 900,560\nset output {}\nset title {}\nset ylabel {}\nset xtics ({})\n"
            "set xrange [-0.6:{}.6]\nset grid ytics\nset key below\n{}"
            "plot {} index 0 using ($1-0.12):2 with points pt 7 ps 0.6 title 'one motion', \\\n"
            "     {} index 1 using ($1+0.12):2:3:4 with yerrorbars pt 5 ps 1.2 lw 2 title 'median, p10-p90'\n",
            std::string(term) == "png" ? "pngcairo" : "svg", quoted(tmp.string()),
            quoted(fmt::format("{} across {} motions ({})", metric, values[{metric, cs[0]}].size(), folder)),
            quoted(metric + " (" + units[metric] + ")"), xtics, cs.size() - 1, log ? "set logscale y\n" : "",
            quoted(dat.string()), quoted(dat.string()));
        write_file_atomic(gp, script);
        const int rc = spawn_wait({"gnuplot", gp.string()});
        if (rc != 0 || !fs::exists(tmp)) {
          std::error_code ec;
          fs::remove(tmp, ec);
          fs::remove(gp, ec);
          fs::remove(dat, ec);
          throw IoError(target.string(), fmt::format("gnuplot failed (exit {})", rc));
        }
        fs::rename(tmp, target);
        pictures.push_back(target.filename().string());
      }
      std::error_code ec;
      fs::remove(gp, ec);
      fs::remove(dat, ec);
    }
  }
  return pictures;
}

}  // namespace bap::report
