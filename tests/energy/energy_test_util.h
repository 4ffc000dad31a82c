#pragma once
// Helpers for the energy tests: fixture trees copied to scratch so counters can advance.
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/test_data.h"

namespace bap::test {

inline std::filesystem::path energy_fixture(const std::string& name) {
  return source_dir() / "tests" / "fixtures" / "energy" / name;
}

// A writable copy of a fixture tree.
inline std::filesystem::path energy_fixture_copy(const std::string& name, const std::string& scratch) {
  auto dst = scratch_dir(scratch);
  std::filesystem::copy(energy_fixture(name), dst, std::filesystem::copy_options::recursive);
  return dst;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::trunc);
  out << text << "\n";
}

inline std::filesystem::path powercap_zone(const std::filesystem::path& root, const std::string& zone) {
  return root / "sys" / "class" / "powercap" / zone;
}

}  // namespace bap::test
