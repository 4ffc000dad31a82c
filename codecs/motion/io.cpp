#include "codecs/motion/io.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "base/error.h"

namespace bap {
namespace fs = std::filesystem;

LengthUnit parse_length_unit(const std::string& text) {
  static const std::pair<const char*, double> named[] = {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}};
  for (const auto& [name, metres] : named)
    if (text == name) return {metres, name};
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])) || end != begin + text.size() || errno == ERANGE || !std::isfinite(v) || !(v > 0))
    throw UsageError("'" + text + "' is not a length unit: cm, mm, m, inch or metres per unit (a number > 0)");
  return {v, fmt::format("{} m", v)};
}

fs::path find_asf_for(const fs::path& amc) {
  const std::string stem = amc.stem().string();
  const auto us = stem.find('_');
  const std::string subject = stem.substr(0, us);
  fs::path candidate = amc.parent_path() / (subject + ".asf");
  if (us != std::string::npos && fs::exists(candidate)) return candidate;
  throw UsageError("no ASF given for " + amc.string() + " and " + candidate.string() +
                   " does not exist; pass --asf SKELETON.asf");
}

namespace {
std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

bool is_bvh_path(const fs::path& path) { return lower_extension(path) == ".bvh"; }

Motion read_motion(const fs::path& path, const std::optional<fs::path>& asf, const ReadOptions& opt) {
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") {
    if (asf) throw UsageError("--asf does not apply to a BVH file (" + path.string() + ")");
    return read_bvh(path, opt);
  }
  if (ext == ".amc") {
    const fs::path skel_path = asf ? *asf : find_asf_for(path);
    Skeleton s = read_asf(skel_path, opt);
    return read_amc(path, s, opt);
  }
  throw UsageError("cannot tell the format of " + path.string() + ": expected .amc or .bvh");
}

}  // namespace bap
