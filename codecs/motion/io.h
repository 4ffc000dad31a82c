#pragma once
// ASF/AMC/BVH readers and writers. Every reader throws InputError{file, line, reason} on bad input.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "base/atomic_file.h"
#include "codecs/motion/motion.h"

namespace bap {

// A BVH's length unit (BVH files store none): `cm`, `mm`, `m`, `inch`, or metres per unit as a number.
struct LengthUnit {
  double metres_per_unit = 0;
  std::string name;  // "cm", or "0.001 m" for a number
};
// Throws UsageError for anything but cm | mm | m | inch | a finite number > 0 (metres per unit).
LengthUnit parse_length_unit(const std::string& text);

struct ReadOptions {
  double fps = 120.0;                 // AMC stores none; CMU captured at 120
  std::optional<LengthUnit> bvh_length_unit;  // empty: assumed CMU's inches/0.45 (Skeleton::unit_origin says so)
  LevelMap levels{};
  std::size_t max_file_bytes = kDefaultMaxFileBytes;
  std::size_t max_line_bytes = 1 << 16;
};

// Parsers on text already in memory (`name` is used in errors); the file versions read then parse.
Skeleton parse_asf(std::string_view text, const std::string& name, const ReadOptions& opt = {});
Motion parse_amc(std::string_view text, const std::string& name, const Skeleton& skeleton, const ReadOptions& opt = {});
Motion parse_bvh(std::string_view text, const std::string& name, const ReadOptions& opt = {});

Skeleton read_asf(const std::filesystem::path& path, const ReadOptions& opt = {});
Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton, const ReadOptions& opt = {});
Motion read_bvh(const std::filesystem::path& path, const ReadOptions& opt = {});

// `SS.asf` beside `SS_TT.amc`; throws UsageError when it is not there.
std::filesystem::path find_asf_for(const std::filesystem::path& amc);

// A .bvh file name (any case): what read_motion reads as BVH.
bool is_bvh_path(const std::filesystem::path& path);

// Reads .amc (with `asf`, or the one found beside it) or .bvh by extension.
Motion read_motion(const std::filesystem::path& path, const std::optional<std::filesystem::path>& asf = {},
                   const ReadOptions& opt = {});

// Writes AMC text (`:FULLY-SPECIFIED`, `:DEGREES`), with enough digits that reading it back gives the same floats.
std::string format_amc(const Motion& m);
void write_amc(const std::filesystem::path& path, const Motion& m);  // atomic

// Writes BVH text for a motion on a BVH skeleton (End Sites included), floats round-tripping exactly.
std::string format_bvh(const Motion& m);
void write_bvh(const std::filesystem::path& path, const Motion& m);  // atomic

}  // namespace bap
