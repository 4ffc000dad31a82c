#include "energy/profiles.h"

#include <algorithm>
#include <cstdlib>

#include "base/error.h"
#include "base/resources.h"

namespace bap {

std::filesystem::path energy_profile_dir() {
  if (const char* env = std::getenv("BAPBENCH_ENERGY_PROFILES"); env && *env) return env;
  return resource_path("energy/profiles");
}

std::vector<std::string> list_energy_profiles(std::string_view kind) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(energy_profile_dir() / kind, ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::filesystem::path find_energy_profile(std::string_view kind, std::string_view name_or_path) {
  std::filesystem::path p(name_or_path);
  std::error_code ec;
  if (p.extension() == ".json" && std::filesystem::is_regular_file(p, ec)) return p;
  auto candidate = energy_profile_dir() / kind / (std::string(name_or_path) + ".json");
  if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  std::string known;
  for (const auto& n : list_energy_profiles(kind)) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("unknown " + std::string(kind) + " profile '" + std::string(name_or_path) + "' (known: " +
                   (known.empty() ? "none in " + (energy_profile_dir() / kind).string() : known) + ")");
}

}  // namespace bap
