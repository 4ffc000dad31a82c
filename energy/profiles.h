#pragma once
// Where the model parameter files live: energy/profiles/<kind>/<name>.json (kind: wnic, bus, cpu).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace bap {

// The environment variable BAPBENCH_ENERGY_PROFILES overrides resource_path("energy/profiles") (base/resources.h).
std::filesystem::path energy_profile_dir();
// Profile names of one kind, sorted.
std::vector<std::string> list_energy_profiles(std::string_view kind);
// A name ("paper-eq10") or a path to a .json file. Throws UsageError naming the known profiles.
std::filesystem::path find_energy_profile(std::string_view kind, std::string_view name_or_path);

}  // namespace bap
