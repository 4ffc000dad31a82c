#include "bench/cli/time_limit.h"

#include "bench/cli/command.h"

namespace bap::cli {

void add_time_limit_option(CLI::App& sub, double& seconds) {
  sub.add_option("--time-limit", seconds,
                 "after this many seconds start no new work (clip, frontier point, search task), write what is done "
                 "and exit 5; 0: no limit")
      ->check(non_negative())
      ->type_name("SECONDS")
      ->capture_default_str();
}

}  // namespace bap::cli
