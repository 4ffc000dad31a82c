#include "bench/runner/corpus.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "base/atomic_file.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "reports/csv.h"

namespace bap::bench {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

Corpus from_manifest(const fs::path& dir, const fs::path& manifest) {
  Corpus c;
  c.root = dir;
  c.source = "clips.csv";
  report::CsvTable t = report::read_csv(manifest);
  for (const char* col : {"clip", "motion", "file", "asf", "source_fps"}) try {
      (void)t.column(col);
    } catch (const std::out_of_range&) {
      throw InputError::at_line(manifest.string(), 1, std::string("no '") + col + "' column (clip,motion,file,asf,source_fps)");
    }
  std::set<std::string> motions, clips;
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    const std::size_t line = r + 2;
    ClipSpec s;
    s.clip = t.at(r, "clip");
    s.motion = t.at(r, "motion");
    s.path = fs::path(t.at(r, "file")).lexically_normal().generic_string();
    s.file = dir / t.at(r, "file");
    if (!t.at(r, "asf").empty()) s.asf = dir / t.at(r, "asf");
    if (s.clip.empty() || s.motion.empty() || s.path.empty())
      throw InputError::at_line(manifest.string(), line, "clip, motion and file must not be empty");
    if (!s.bvh() && s.asf.empty()) throw InputError::at_line(manifest.string(), line, "an .amc clip needs its asf");
    double fps = 0;
    try {
      fps = std::stod(t.at(r, "source_fps"));
    } catch (const std::exception&) {
      fps = 0;
    }
    if (!(fps > 0)) throw InputError::at_line(manifest.string(), line, "source_fps must be a positive number");
    s.source_fps = fps;
    if (!motions.insert(s.motion).second)
      throw InputError::at_line(manifest.string(), line, "motion '" + s.motion + "' listed twice (one clip per motion)");
    if (!clips.insert(s.clip).second)
      throw InputError::at_line(manifest.string(), line, "clip '" + s.clip + "' listed twice");
    c.clips.push_back(std::move(s));
  }
  return c;
}

// Labels from file names; a name shared by several files gets its extension, then its path.
void label_discovered(std::vector<ClipSpec>& clips) {
  auto count = [&](auto key) {
    std::map<std::string, int> n;
    for (const auto& s : clips) ++n[key(s)];
    return n;
  };
  auto stem = [](const ClipSpec& s) { return s.file.stem().string(); };
  auto stem_ext = [&](const ClipSpec& s) { return stem(s) + "-" + lower_extension(s.file).substr(1); };
  const auto by_stem = count(stem);
  const auto by_stem_ext = count(stem_ext);
  for (auto& s : clips) {
    if (by_stem.at(stem(s)) == 1) {
      s.clip = stem(s);
    } else if (by_stem_ext.at(stem_ext(s)) == 1) {
      s.clip = stem_ext(s);
    } else {
      s.clip = fs::path(s.path).replace_extension().generic_string() + "-" + lower_extension(s.file).substr(1);
      std::replace(s.clip.begin(), s.clip.end(), '/', '_');
    }
    s.motion = s.clip;
  }
}

Corpus discovered(const fs::path& dir, bool keep_going) {
  Corpus c;
  c.root = dir;
  c.source = "discovered";
  std::vector<fs::path> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw IoError(dir.string(), ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw IoError(dir.string(), ec.message());
    const std::string e = lower_extension(it->path());
    if ((e == ".amc" || e == ".bvh") && it->is_regular_file()) files.push_back(it->path());
  }
  std::vector<ClipSpec> clips;
  for (const auto& f : files) {
    ClipSpec s;
    s.file = f;
    s.path = f.lexically_relative(dir).generic_string();
    if (lower_extension(f) == ".amc") {
      try {
        s.asf = find_asf_for(f);
      } catch (const UsageError&) {
        const std::string stem = f.stem().string();
        InputError e = InputError::whole_file(
            f.string(), fmt::format("no skeleton: expected {}.asf beside it (CMU layout SS/SS_TT.amc with SS.asf)",
                                    stem.substr(0, stem.find('_'))));
        if (!keep_going) throw e;
        c.skipped.push_back({s.path, e.what()});
        continue;
      }
    } else {
      s.source_fps = 0;  // the BVH's own Frame Time
    }
    clips.push_back(std::move(s));
  }
  std::sort(clips.begin(), clips.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  label_discovered(clips);
  c.clips = std::move(clips);
  if (c.clips.empty() && c.skipped.empty()) throw UsageError("no clips.csv and no .amc or .bvh files below " + dir.string());
  return c;
}

}  // namespace

bool ClipSpec::bvh() const { return lower_extension(file) == ".bvh"; }

Corpus discover_corpus(const fs::path& dir, bool keep_going) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir.string(), "not a folder (--data takes a folder with clips.csv or motion files)");
  const fs::path manifest = dir / "clips.csv";
  if (fs::exists(manifest)) return from_manifest(dir, manifest);
  return discovered(dir, keep_going);
}

std::vector<ClipSpec> read_clip_manifest(const fs::path& dir) { return discover_corpus(dir).clips; }

Motion read_clip(const ClipSpec& spec) {
  ReadOptions ro;
  ro.levels = spec.levels;
  Motion m;
  if (spec.bvh()) {
    ro.bvh_length_unit = spec.length_unit;
    m = read_bvh(spec.file, ro);
  } else {
    ro.fps = spec.source_fps;
    m = read_amc(spec.file, read_asf(spec.asf, ro), ro);
  }
  if (spec.frames.empty()) return m;
  // A corpus's clips differ in length: B past a clip's end stops at its end, A past it is refused.
  const auto [a, b] = parse_frame_range(spec.frames, std::numeric_limits<Eigen::Index>::max() / 2);
  if (a >= m.frames())
    throw UsageError(fmt::format("--frames {}: {} has frames 1..{}", spec.frames, spec.clip, m.frames()));
  return trim(m, a, std::min<Eigen::Index>(b, m.frames()));
}

void apply_reading(std::vector<ClipSpec>& clips, const ClipReading& reading) {
  const bool amc = std::any_of(clips.begin(), clips.end(), [](const ClipSpec& c) { return !c.bvh(); });
  if (!amc && (!reading.asf.empty() || reading.source_fps > 0))
    throw UsageError(std::string(reading.asf.empty() ? "--source-fps" : "--asf") +
                     " applies to AMC clips, and no clip here is an AMC (a BVH carries its skeleton and rate)");
  const LevelMap levels = reading.levels.empty() ? LevelMap{} : LevelMap::parse(reading.levels);
  for (ClipSpec& c : clips) {
    c.levels = levels;
    c.frames = reading.frames;
    if (c.bvh()) continue;
    if (!reading.asf.empty()) c.asf = reading.asf;
    if (reading.source_fps > 0) c.source_fps = reading.source_fps;
  }
}

void apply_length_unit(std::vector<ClipSpec>& clips, const std::optional<LengthUnit>& unit) {
  if (!unit) return;
  bool any = false;
  for (ClipSpec& c : clips)
    if (c.bvh()) {
      c.length_unit = unit;
      any = true;
    }
  if (!any) throw UsageError("--length-unit applies to BVH files, and no clip here is a BVH (an ASF states its unit)");
}

std::string file_xxh64(const fs::path& p) {
  auto bytes = read_binary_file(p, kDefaultMaxFileBytes);
  return fmt::format("{:016x}", hash64(bytes));
}

std::string corpus_fingerprint(const Corpus& c) {
  std::string list;
  for (const auto& s : c.clips) {
    std::error_code ec;
    const auto size = fs::file_size(s.file, ec);
    list += fmt::format("{}\t{}\t{}\n", s.path, ec ? std::string("?") : std::to_string(size), s.motion);
  }
  return fmt::format("{:016x}", hash64(std::string_view(list)));
}

std::string Shard::label() const { return fmt::format("{}/{}", k, n); }

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&] { return UsageError("--shard takes K/N with 1 <= K <= N (e.g. 2/4), not '" + text + "'"); };
  if (slash == std::string::npos) throw bad();
  Shard s;
  try {
    std::size_t used_k = 0, used_n = 0;
    const std::string ks = text.substr(0, slash), ns = text.substr(slash + 1);
    s.k = std::stoi(ks, &used_k);
    s.n = std::stoi(ns, &used_n);
    if (used_k != ks.size() || used_n != ns.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (s.n < 1 || s.k < 1 || s.k > s.n) throw bad();
  return s;
}

int shard_of(const std::string& path, int n) {
  // ⌊h·n / 2^64⌋ (Lemire's multiply-shift): the hash's high bits pick the shard.
  const unsigned __int128 h = hash64(std::string_view(path));
  return static_cast<int>((h * static_cast<unsigned>(n)) >> 64) + 1;
}

std::vector<ClipSpec> select_shard(const std::vector<ClipSpec>& clips, int k, int n) {
  if (n < 1 || k < 1 || k > n) throw UsageError(fmt::format("shard {}/{} does not exist", k, n));
  std::vector<ClipSpec> out;
  for (const auto& c : clips)
    if (shard_of(c.path, n) == k) out.push_back(c);
  return out;
}

ClipSelection select_clips(const fs::path& data, const std::vector<std::string>& only, const Shard& shard,
                           bool keep_going, const std::optional<LengthUnit>& length_unit) {
  ClipSelection sel;
  sel.shard = shard;
  sel.corpus = discover_corpus(data, keep_going);
  if (!only.empty()) {
    const std::set<std::string> wanted(only.begin(), only.end());
    std::erase_if(sel.corpus.clips, [&](const auto& s) { return !wanted.count(s.clip) && !wanted.count(s.motion); });
    if (sel.corpus.clips.empty()) {
      std::string list;
      for (const auto& w : only) list += (list.empty() ? "" : ",") + w;
      throw UsageError("--clips " + list + " matches no clip in " + data.string());
    }
  }
  apply_length_unit(sel.corpus.clips, length_unit);
  for (std::size_t i = 0; i < sel.corpus.clips.size(); ++i) sel.corpus_index[sel.corpus.clips[i].clip] = i;
  sel.clips = select_shard(sel.corpus.clips, shard.k, shard.n);
  return sel;
}

}  // namespace bap::bench
