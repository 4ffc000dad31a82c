// The real engines: a single-node Slurm (munged, slurmctld, slurmd on loopback) running the
// tables array and its dependent merge, and GNU parallel; each merge must equal one process's run.
#include <unistd.h>

#include <chrono>
#include <regex>
#include <thread>

#include "cluster_util.h"

using namespace bap;
namespace fs = std::filesystem;
using test::quote;

namespace {

// Deterministic columns don't depend on timing: one repetition, a coarse nd grid, 33 fps only. No
// frontier inside tables (three quarters of a run's time): the frontier's own shards are tested below,
// and the merge of tables' frontier.csv by the two-shard default-tables test. The engines are tested on
// nine clips of the shared corpus (its shorter trials, a BVH file among them, every shard of 4 holding
// some), not all nineteen: what they orchestrate does not grow with the corpus, their time does.
std::string corpus_options(const std::string& clips =
                               "02_01,02_03,02_04,16_01,16_03,16_05,16_09,35_01,131_01-bvh") {
  return " --data " + quote(test::shared_data_dir().string()) + " --clips " + clips +
         " --fps 33 --no-native --min-reps 1 --min-time 0 --max-nd-values 6 --meters none --no-frontier";
}

std::string script(const std::string& rel) { return quote((test::source_dir() / rel).string()); }

// The frontier's shards: three clips of the shared corpus, a few codecs, the reduced grid.
std::string frontier_options() {
  return " --data " + quote(test::shared_data_dir().string()) +
         " --reduced --fps 33 --clips 02_03,16_05,131_01-bvh --codecs bapindex,mpeg4-fast,zfp --min-reps 1 --min-time 0"
         " --meters none --no-plots";
}

fs::path frontier_reference(const fs::path& dir) {
  test::Result r = test::run_bapbench("frontier --out " + quote(dir.string()) + frontier_options());
  INFO(r.out);
  REQUIRE(r.code == 0);
  return dir;
}

fs::path reference_run(const fs::path& dir) {
  test::Result r = test::run_bapbench("tables --out " + quote(dir.string()) + corpus_options());
  INFO(r.out);
  REQUIRE(r.code == 0);
  return dir;
}

std::string tail_of(const fs::path& p, std::size_t n = 2000) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return "(no " + p.string() + ")";
  std::string s = read_text_file(p, 1 << 26);
  return p.string() + ":\n" + (s.size() > n ? s.substr(s.size() - n) : s);
}

// The daemons live as long as this object, and no longer than this process (the script's watchdog).
class LocalSlurm {
 public:
  LocalSlurm() {
    char tmpl[] = "/tmp/bapbench-slurm-XXXXXX";  // short: munge's socket path must fit sun_path
    REQUIRE(::mkdtemp(tmpl));
    dir_ = tmpl;
    test::Result r = test::run_shell(script("tests/cluster/local-slurm") + " up " + quote(dir_.string()) + " --watch " +
                                     std::to_string(::getpid()));
    if (r.code != 0) {
      down();
      FAIL("could not start a local Slurm:\n" << r.out);
    }
    std::smatch m;
    REQUIRE(std::regex_search(r.out, m, std::regex("export SLURM_CONF=(\\S+)")));
    ::setenv("SLURM_CONF", m[1].str().c_str(), 1);
  }
  ~LocalSlurm() { down(); }
  const fs::path& dir() const { return dir_; }
  std::string logs() const {
    return tail_of(dir_ / "log" / "slurmctld.log") + "\n" + tail_of(dir_ / "log" / "slurmd.log");
  }

 private:
  void down() {
    if (dir_.empty()) return;
    test::run_shell(script("tests/cluster/local-slurm") + " down " + quote(dir_.string()));
    ::unsetenv("SLURM_CONF");
    std::error_code ec;
    fs::remove_all(dir_, ec);
    dir_.clear();
  }
  fs::path dir_;
};

}  // namespace

TEST_CASE("Slurm: the tables array in 4 shards and its dependent merge equal one process's run", "[cluster][slurm]") {
  const fs::path d = test::scratch_dir("cluster-slurm");
  const fs::path one = reference_run(d / "one");
  LocalSlurm slurm;
  const fs::path results = d / "results";
  test::Result sub = test::run_shell("BAPBENCH=" + quote(test::bapbench()) + " " + script("scripts/slurm/submit") +
                                     " -n 4 " + quote(results.string()) + " --" + corpus_options());
  INFO(sub.out);
  REQUIRE(sub.code == 0);
  std::smatch m;
  REQUIRE(std::regex_search(sub.out, m, std::regex("tables array (\\d+) \\(4 shards\\), merge (\\d+)")));
  const std::string array = m[1], merge = m[2];

  // Bounded wait: the 4 tasks run one after another (--exclusive on one node), then the merge.
  const auto t0 = std::chrono::steady_clock::now();
  std::string queue;
  for (;;) {
    test::Result q = test::run_shell("squeue -h -o '%i %T' -j " + array + "," + merge);
    queue = q.out;
    if (q.code == 0 && queue.find_first_not_of(" \n") == std::string::npos) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::minutes(10))
      FAIL("the jobs did not end within 10 minutes:\n" << queue << slurm.logs());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  test::Result jobs = test::run_shell("scontrol -o show job " + array + " ; scontrol -o show job " + merge);
  INFO(jobs.out);
  INFO(tail_of(results / "logs" / ("merge-" + merge + ".out")));
  INFO(slurm.logs());
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t pos = 0; (pos = jobs.out.find(what, pos)) != std::string::npos; ++pos) ++n;
    return n;
  };
  CHECK(count("JobState=COMPLETED") == 5);  // 4 array tasks and the merge
  CHECK(count(" ExitCode=0:0") == 5);
  for (int k = 1; k <= 4; ++k) {
    const auto mj = test::read_json(results / ("shard-" + std::to_string(k) + "-of-4") / "machine.json");
    CHECK(mj["shard"]["k"] == k);
    CHECK(!mj["data"].empty());
  }
  REQUIRE(fs::exists(results / "merged" / "machine.json"));
  CHECK(test::check_same_deterministic(one, results / "merged") > 1000);
  CHECK(fs::exists(results / "merged" / "distribution.csv"));

  // The frontier array (scripts/slurm/frontier.sbatch) and its merge, through the same daemons.
  const fs::path fone = frontier_reference(d / "frontier-one");
  const fs::path fresults = d / "frontier-results";
  test::Result fsub = test::run_shell("BAPBENCH=" + quote(test::bapbench()) + " " + script("scripts/slurm/submit") +
                                      " --frontier -n 2 " + quote(fresults.string()) + " --" + frontier_options());
  INFO(fsub.out);
  REQUIRE(fsub.code == 0);
  REQUIRE(std::regex_search(fsub.out, m, std::regex("frontier array (\\d+) \\(2 shards\\), merge (\\d+)")));
  const std::string farray = m[1], fmerge = m[2];
  for (;;) {
    test::Result q = test::run_shell("squeue -h -o '%i %T' -j " + farray + "," + fmerge);
    if (q.code == 0 && q.out.find_first_not_of(" \n") == std::string::npos) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::minutes(12))
      FAIL("the frontier jobs did not end in time:\n" << q.out << slurm.logs());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  INFO(tail_of(fresults / "logs" / ("merge-" + fmerge + ".out")));
  REQUIRE(fs::exists(fresults / "merged" / "machine.json"));
  CHECK(test::check_same_frontier(fone, fresults / "merged").cells > 300);
}

TEST_CASE("GNU parallel: 4 shards on local cores and the merge equal one process's run", "[cluster][parallel]") {
  const fs::path d = test::scratch_dir("cluster-parallel");
  const fs::path one = reference_run(d / "one");
  const fs::path results = d / "results";
  test::Result r = test::run_shell("BAPBENCH=" + quote(test::bapbench()) + " timeout 600 " +
                                   script("scripts/parallel-tables") + " -n 4 -j 2 " + quote(results.string()) +
                                   " --" + corpus_options());
  INFO(r.out);
  INFO(tail_of(results / "logs" / "joblog"));
  REQUIRE(r.code == 0);
  for (int k = 1; k <= 4; ++k) CHECK(fs::exists(results / ("shard-" + std::to_string(k) + "-of-4") / "machine.json"));
  CHECK(test::check_same_deterministic(one, results / "merged") > 1000);
  CHECK(fs::exists(results / "merged" / "distribution.csv"));

  // --frontier: the same shards of `bapbench frontier`, merged into one frontier.
  const fs::path fone = frontier_reference(d / "frontier-one");
  test::Result f = test::run_shell("BAPBENCH=" + quote(test::bapbench()) + " timeout 600 " +
                                   script("scripts/parallel-tables") + " --frontier -n 2 -j 2 " +
                                   quote((d / "frontier").string()) + " --" + frontier_options());
  INFO(f.out);
  REQUIRE(f.code == 0);
  for (int k = 1; k <= 2; ++k)
    CHECK(fs::exists(d / "frontier" / ("shard-" + std::to_string(k) + "-of-2") / "frontier.csv"));
  CHECK(test::check_same_frontier(fone, d / "frontier" / "merged").cells > 300);

  // The same through --sshloginfile, with ':' (this machine) as the only host.
  std::ofstream(d / "hosts") << "2/:\n";
  test::Result s = test::run_shell("BAPBENCH=" + quote(test::bapbench()) + " timeout 600 " +
                                   script("scripts/parallel-tables") + " -n 2 --sshloginfile " +
                                   quote((d / "hosts").string()) + " " + quote((d / "ssh").string()) + " --" +
                                   corpus_options("02_03,16_05,131_01-bvh"));
  INFO(s.out);
  REQUIRE(s.code == 0);
  CHECK(report::read_csv(d / "ssh" / "merged" / "fps33" / "table2.csv").rows().size() == 3);
}
