#pragma once
// Where tests find their clips: the project's data/ always; ../shared/data/ when present.
#include <filesystem>
#include <string>
#include <vector>

namespace bap::test {

inline std::filesystem::path source_dir() { return BAPBENCH_SOURCE_DIR; }
inline std::filesystem::path data_dir() { return source_dir() / "data"; }
inline std::filesystem::path data_file(const std::string& name) { return data_dir() / name; }
// ../shared/data/cmu next to the checkout, or empty when absent (a test that needs it then fails).
inline std::filesystem::path shared_cmu_dir() {
  auto p = source_dir().parent_path() / "shared" / "data" / "cmu";
  return std::filesystem::is_directory(p) ? p : std::filesystem::path{};
}
// The default clips (data/README.md), one per motion type.
inline const std::vector<std::string>& default_clips() {
  static const std::vector<std::string> clips = {"02_03", "02_01", "35_01", "16_01", "16_05", "05_02", "131_01"};
  return clips;
}
// A fresh, empty scratch folder under the build tree.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto p = std::filesystem::path(BAPBENCH_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace bap::test
