#include "bench/cli/build_info.h"

#include "bapbench_commit.h"  // generated in the build tree on every build

namespace bap::cli {

const std::string& build_commit() {
  static const std::string c = BAPBENCH_GIT_COMMIT;
  return c;
}

report::BuildInfo build_info() {
  return {BAPBENCH_VERSION, BAPBENCH_COMPILER, BAPBENCH_CXX_FLAGS, BAPBENCH_SOURCE_DIR, build_commit()};
}

}  // namespace bap::cli
