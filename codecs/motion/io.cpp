#include "codecs/motion/io.h"

#include <algorithm>

#include "codecs/common/error.h"

namespace bap {
namespace fs = std::filesystem;

fs::path find_asf_for(const fs::path& amc) {
  const std::string stem = amc.stem().string();
  const auto us = stem.find('_');
  const std::string subject = stem.substr(0, us);
  fs::path candidate = amc.parent_path() / (subject + ".asf");
  if (us != std::string::npos && fs::exists(candidate)) return candidate;
  throw UsageError("no ASF given for " + amc.string() + " and " + candidate.string() +
                   " does not exist; pass --asf SKELETON.asf");
}

Motion read_motion(const fs::path& path, const std::optional<fs::path>& asf, const ReadOptions& opt) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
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
