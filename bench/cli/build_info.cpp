#include "bench/cli/build_info.h"

#include "bapbench_commit.h"  // generated in the build tree on every build

namespace bap::cli {

const std::string& build_commit() {
  static const std::string c = BAPBENCH_GIT_COMMIT;
  return c;
}

}  // namespace bap::cli
