#pragma once
// The clips a run measures: a data folder's clips.csv, or every .amc (with its SS.asf beside it) and
// .bvh found below the folder, as in CMU's `subjects/NN/NN_TT.amc` layout. And the shard of them one
// task of a cluster job measures.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "codecs/motion/io.h"

namespace bap::bench {

struct ClipSpec {
  std::string clip, motion;      // id and label; motion names the fig*_<motion>.csv files, so it is unique
  std::string path;              // relative to the data folder, '/'-separated: the shard key
  std::filesystem::path file, asf;  // asf is empty for BVH
  double source_fps = 120;       // AMC stores none (CMU captured at 120); BVH files carry their own
  std::optional<LengthUnit> length_unit;  // BVH only (--length-unit); empty: assumed
  LevelMap levels{};             // --levels
  std::string frames;            // --frames A:B of the clip as read, before any --fps reduction; "" = all
  bool bvh() const;
};

// A file that discovery or parsing refused, and why (the `bapbench: <file>:<line>: <reason>` text).
struct SkippedFile {
  std::string path, error;
};

struct Corpus {
  std::filesystem::path root;
  std::string source;               // "clips.csv" or "discovered"
  std::vector<ClipSpec> clips;      // manifest order, or sorted by path
  std::vector<SkippedFile> skipped; // only with keep_going
};

// DIR/clips.csv (clip,motion,file,asf,source_fps; asf empty for a .bvh) when there is one; otherwise
// every .amc and .bvh below DIR, sorted by relative path, labelled by file name (131_01; 131_01-bvh
// when an .amc of that name is there too). An .amc without its SS.asf beside it is an InputError, or,
// with keep_going, a SkippedFile. Throws UsageError when nothing is found.
Corpus discover_corpus(const std::filesystem::path& dir, bool keep_going = false);
std::vector<ClipSpec> read_clip_manifest(const std::filesystem::path& dir);  // discover_corpus(dir).clips

// The motion of one clip (AMC with its ASF at source_fps, or BVH at its own frame time and length_unit).
Motion read_clip(const ClipSpec& spec);
// --length-unit for a corpus: given to every BVH clip (an ASF states its own unit). A unit given to a
// corpus without BVH clips is a UsageError: it would change nothing.
void apply_length_unit(std::vector<ClipSpec>& clips, const std::optional<LengthUnit>& unit);

// `tables` and `frontier` read every clip as the motion commands read one: --asf (one skeleton for
// every AMC clip), --source-fps (every AMC clip's rate), --frames A:B (of each clip as read; B past a
// clip's end stops at its end) and --levels. An --asf or --source-fps given to a corpus without AMC
// clips is a UsageError: it would change nothing.
struct ClipReading {
  std::string asf;
  double source_fps = 0;  // 0: the corpus's (clips.csv, or CMU's 120)
  std::string frames;
  std::string levels;     // "": clamp:6
};
void apply_reading(std::vector<ClipSpec>& clips, const ClipReading& reading);

// xxh64 of a file's bytes, 16 hex digits.
std::string file_xxh64(const std::filesystem::path& p);
// xxh64 over every clip's path and byte size: equal for two runs that saw the same corpus.
std::string corpus_fingerprint(const Corpus& c);

// --shard K/N: task K (1..N) of N measures the clips with ⌊xxh64(path)·N / 2^64⌋ = K − 1. The
// assignment depends on a clip's own path only, so adding clips never moves the others.
struct Shard {
  int k = 1, n = 1;
  std::string label() const;  // "2/4"
};
Shard parse_shard(const std::string& text);  // throws UsageError
int shard_of(const std::string& path, int n);  // 1..n
std::vector<ClipSpec> select_shard(const std::vector<ClipSpec>& clips, int k, int n);

// The clips one run of `tables` or `frontier` measures: the corpus below `data`, narrowed to `only`
// (clip ids or motion labels; none given: every clip; none matching: UsageError), then this shard's.
// A stated BVH length unit applies to the whole corpus before the shard is cut (apply_length_unit).
struct ClipSelection {
  Corpus corpus;                                    // after `only`: what every shard of a split is cut from
  std::vector<ClipSpec> clips;                      // this shard's, in corpus order
  std::map<std::string, std::size_t> corpus_index;  // clip -> position in corpus.clips: a merge's row order
  Shard shard;
};
ClipSelection select_clips(const std::filesystem::path& data, const std::vector<std::string>& only, const Shard& shard,
                           bool keep_going, const std::optional<LengthUnit>& length_unit = std::nullopt);

}  // namespace bap::bench
