#include "base/resources.h"

#include <cstdlib>
#include <system_error>

namespace bap {

std::filesystem::path self_exe() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : p;
}

std::filesystem::path resource_root() {
  if (const char* env = std::getenv("BAPBENCH_HOME"); env && *env) return env;
  std::error_code ec;
  if (const auto exe = self_exe(); !exe.empty()) {
    // BAPBENCH_DATADIR_FROM_BIN: the install's share/bapbench relative to its bin/ (GNUInstallDirs).
    const auto installed = exe.parent_path() / BAPBENCH_DATADIR_FROM_BIN;
    if (std::filesystem::is_directory(installed / "scripts", ec)) return installed.lexically_normal();
  }
  return BAPBENCH_SOURCE_DIR;
}

std::filesystem::path resource_path(const std::filesystem::path& relative) { return resource_root() / relative; }

}  // namespace bap
