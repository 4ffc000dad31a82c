// bapbench search: the options of the QCP search of sec. 4.3 (bench/runner/search_job.h runs it).
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "bench/cli/run_args.h"
#include "bench/runner/run_record.h"
#include "bench/runner/search_job.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::cli {
namespace {

struct SearchArgs {
  MotionArgs motion;
  bench::SearchJob job;  // the options with their defaults
  std::string bits;      // --bits as given: one index width or several
  bool both_layouts = false;
  std::map<std::string, std::string> shared;  // the bapindex options given, by name
  std::map<std::string, CLI::Option*> shared_flags;
};

// The bapindex options every grid point shares: flags generated from the codec's own specs, so their
// help, ranges and errors are the codec's.
const std::vector<std::string> kSharedOptions = {"lut", "alpha", "rqt", "closed-loop", "unwrap", "pack"};

const OptionSpec& bapindex_spec(const std::string& name) {
  for (const auto& s : bapindex::option_specs())
    if (s.name == name) return s;
  throw std::logic_error("bapindex declares no option " + name);
}

void add_shared_options(CLI::App& sub, SearchArgs& a) {
  for (const auto& name : kSharedOptions) {
    const OptionSpec& spec = bapindex_spec(name);
    a.shared_flags[name] =
        spec.kind == OptionKind::flag
            ? sub.add_flag("--" + name, a.shared[name], spec.help + " (bare = 1; --" + name + " 0 or --" + name + "=0)")
            : sub.add_option("--" + name, a.shared[name], spec.help)
                  ->type_name(spec.type_label())
                  ->default_str(spec.default_value);
  }
  const OptionSpec& bits = bapindex_spec("bits");
  sub.add_option("--bits", a.bits, bits.help + " to try: one, or several comma-separated (4,6,8)")
      ->type_name(bits.type_label() + "[,...]")
      ->default_str(bits.default_value);
}

// Each --bits value checked by bapindex's spec: "bapindex: --bits: '17' is not an integer in 1..16".
std::vector<int> bits_list(const std::string& text) {
  const OptionSpec& spec = bapindex_spec("bits");
  std::vector<int> out;
  for (const std::string& item : bench::split_list(text.empty() ? spec.default_value : text)) {
    spec.check(bapindex::kName, item);
    out.push_back(std::stoi(item));
  }
  if (out.empty()) throw UsageError(std::string(bapindex::kName) + ": --bits: '" + text + "' names no index width");
  return out;
}

void run_search(const SearchArgs& a) {
  // Every option, then the grid's path, before the motion is read.
  bench::SearchJob job = a.job;
  CodecOptions given;
  for (const auto& [name, opt] : a.shared_flags)
    if (opt->count() > 0) given[name] = a.shared.at(name);
  job.search.base = bapindex::parse_options(given);  // the codec's checks, its messages
  job.search.bits = bits_list(a.bits);
  job.search.packs = a.both_layouts ? std::vector<bool>{false, true} : std::vector<bool>{job.search.base.pack};
  job.budget_given = job.search.budget_bytes > 0;
  if (!job.grid.empty()) check_output_file(job.grid, "--grid");  // before the search, not after it
  const Motion m = a.motion.load();
  set_exit_code(bench::run_search_job(job, m));
}

const Registration reg(
    "search",
    "QCP search (sec. 4.3): minimise T^γ·DEF^δ over FDF × nd × b subject to file bytes ≤ ⌊f·4mn⌋ (or --budget-bytes); "
    "exit 1 when nothing is feasible",
    [](CLI::App& sub) {
      auto a = std::make_shared<SearchArgs>();
      a->motion.add(sub);
      sub.add_option("--f", a->job.search.f, "size budget as a fraction of the raw 4mn bytes: the file may take ⌊f·4mn⌋ bytes (eq. 6)")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--budget-bytes", a->job.search.budget_bytes,
                     "size budget in file bytes instead of --f (e.g. an MPEG-4 file's size, as Table 2)")
          ->check(positive())
          ->excludes("--f");
      sub.add_option("--gamma", a->job.search.gamma, "exponent of T in M (eq. 9)")->check(non_negative())->capture_default_str();
      sub.add_option("--delta", a->job.search.delta, "exponent of DEF in M (eq. 9)")->check(non_negative())->capture_default_str();
      sub.add_option("--nd-min", a->job.search.nd_min, "smallest segment length")->check(positive())->capture_default_str();
      sub.add_option("--nd-max", a->job.search.nd_max, "largest segment length (default n − 1: one segment)");
      sub.add_option("--nd-step", a->job.search.nd_step, "segment length step")->check(positive())->capture_default_str();
      sub.add_option("--fdf-min", a->job.search.fdf_min, "smallest FDF")->check(non_negative())->capture_default_str();
      sub.add_option("--fdf-max", a->job.search.fdf_max, "largest FDF (default m)");
      sub.add_flag("--both-layouts", a->both_layouts, "enumerate byte and bit-packed indices");
      add_shared_options(sub, *a);
      sub.add_option("-o,--out,--grid", a->job.grid, "write every grid point as CSV (fdf,nd,bits,packed,size_bytes,...)")
          ->type_name("FILE");
      sub.add_flag("--json", a->job.json, "print the result as JSON on stdout instead of text");
      sub.add_option("--threads", a->job.threads, "OpenMP threads (0: every core)")->check(non_negative())->capture_default_str();
      add_progress_option(sub, a->job.progress);
      add_time_limit_option(sub, a->job.time_limit);
      sub.callback([a] { run_search(*a); });
    },
    40);

}  // namespace
}  // namespace bap::cli
