#include "bench/cli/build_info.h"

#include "bapbench_commit.h"  // generated in the build tree on every build
#include "codecs/codec.h"

namespace bap::cli {

const std::string& build_commit() {
  static const std::string c = BAPBENCH_GIT_COMMIT;
  return c;
}

report::BuildInfo build_info() {
  report::BuildInfo b{BAPBENCH_VERSION, BAPBENCH_COMPILER, BAPBENCH_CXX_FLAGS, BAPBENCH_SOURCE_DIR, build_commit()};
  for (const auto& e : codec_registry())
    for (const auto& lib : e.libraries) b.codec_libraries.push_back(lib);
  return b;
}

}  // namespace bap::cli
