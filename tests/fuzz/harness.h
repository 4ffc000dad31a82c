#pragma once
// The fuzz entry points, one per reader or decoder, shared by the libFuzzer binaries (fuzz_main.cpp)
// and the Catch2 replay of every regression input (tests/robustness). An entry point either returns
// (the input was accepted and every invariant held), throws InputError/UsageError (a clean rejection),
// or throws HarnessFailure (a bug: an invariant broke or a decoder believed an absurd header).
// Anything else escaping, a crash or a sanitizer report, is a bug as well.
#include <functional>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "codecs/codec.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/motion.h"
#include "reports/csv.h"

namespace bap::fuzz {

class HarnessFailure : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

inline void require(bool ok, const std::string& what) {
  if (!ok) throw HarnessFailure(what);
}

using Bytes = std::span<const std::uint8_t>;

inline std::string_view as_text(Bytes in) { return {reinterpret_cast<const char*>(in.data()), in.size()}; }
inline std::span<const std::byte> as_bytes(Bytes in) { return std::as_bytes(in); }

// A parser gets the default limits except a smaller file ceiling, so a fuzzer can reach it.
inline ReadOptions fuzz_read_options() {
  ReadOptions o;
  o.max_file_bytes = 1 << 20;
  return o;
}

// Frames whose FK is computed after a successful parse (the `positions` command's path).
inline constexpr Eigen::Index kFkFrames = 4;

inline void check_skeleton(const Skeleton& s) {
  require(!s.bones.empty(), "skeleton without a root");
  require(s.bones[0].parent < 0, "bone 0 is not the root");
  std::size_t dofs = 0;
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const Bone& bone = s.bones[b];
    dofs += bone.dofs.size();
    require(bone.limits.size() == bone.dofs.size(), "bone '" + bone.name + "': limits and dofs differ in number");
    if (b == 0) continue;
    require(bone.parent >= 0 && static_cast<std::size_t>(bone.parent) < s.bones.size(),
            "bone '" + bone.name + "' has no parent in range");
    require(bone.depth == s.bones[static_cast<std::size_t>(bone.parent)].depth + 1,
            "bone '" + bone.name + "' depth is not its parent's + 1");
    for (int c : bone.children)
      require(c > 0 && static_cast<std::size_t>(c) < s.bones.size() &&
                  s.bones[static_cast<std::size_t>(c)].parent == static_cast<int>(b),
              "bone '" + bone.name + "' lists a child that is not its own");
  }
  require(dofs == s.dof_count(), "dof_count() disagrees with the bones");
  (void)s.layout_hash();
  LevelMap lm;
  const int md = s.max_depth();
  for (const auto& bone : s.bones) {
    const int l = lm.level_of(bone.depth, md);
    require(l >= 1 && l <= lm.max_level, "level out of 1..max_level");
  }
}

inline void check_motion(const Motion& m) {
  check_skeleton(m.skeleton);
  require(m.X.rows() >= 1, "an accepted motion has no frames");
  require(static_cast<std::size_t>(m.X.cols()) == m.skeleton.dof_count(), "columns differ from the skeleton's dofs");
  require(m.columns.size() == static_cast<std::size_t>(m.X.cols()), "column list differs from X");
  require(m.X.allFinite(), "an accepted motion holds a non-finite value");
  require(std::isfinite(m.fps) && m.fps > 0, "an accepted motion has a bad fps");
  ForwardKinematics fk(m.skeleton);
  const Eigen::Index k = std::min(m.X.rows(), kFkFrames);
  JointPositions p = fk.positions(m.X.topRows(k));
  require(p.rows() == k && p.cols() == 3 * fk.joints(), "FK output has the wrong shape");
}

// ASF: parse, check the tree, build columns, pose the rest frame.
inline void fuzz_asf(Bytes in) {
  Skeleton s = parse_asf(as_text(in), "fuzz.asf", fuzz_read_options());
  check_skeleton(s);
  require(make_columns(s).size() == s.dof_count(), "make_columns disagrees with dof_count");
  std::vector<float> zero(s.dof_count(), 0.0f);
  std::vector<double> xyz(3 * s.bones.size());
  ForwardKinematics(s).pose(zero.data(), xyz.data());
}

// The fixed skeleton of the AMC target: data/02.asf, read once.
inline const Skeleton& amc_target_skeleton() {
  static const Skeleton s = read_asf(std::string(BAPBENCH_SOURCE_DIR) + "/data/02.asf");
  return s;
}

// AMC against data/02.asf: parse, check, FK, and write-then-read must give the same floats.
inline void fuzz_amc(Bytes in) {
  const Skeleton& skel = amc_target_skeleton();
  Motion m = parse_amc(as_text(in), "fuzz.amc", skel, fuzz_read_options());
  check_motion(m);
  const std::string text = format_amc(m);
  Motion back = parse_amc(text, "fuzz-roundtrip.amc", skel, fuzz_read_options());
  require(back.X.rows() == m.X.rows() && back.X.cols() == m.X.cols(), "AMC round trip changed the shape");
  require(std::memcmp(back.X.data(), m.X.data(), sizeof(float) * static_cast<std::size_t>(m.X.size())) == 0,
          "AMC round trip changed a value");
  require(back.first_frame == m.first_frame, "AMC round trip changed the first frame number");
}

inline void fuzz_bvh(Bytes in) {
  Motion m = parse_bvh(as_text(in), "fuzz.bvh", fuzz_read_options());
  check_motion(m);
}

// The result tables `compare` reads back (another commit's table2.csv): parse, and writing the
// table again must parse to the same cells.
inline void fuzz_csv(Bytes in) {
  const report::CsvTable t = report::parse_csv(std::string(as_text(in)), "fuzz.csv");
  require(!t.header().empty(), "an accepted CSV has no header cells");
  for (const auto& row : t.rows()) require(row.size() == t.header().size(), "a row's width differs from the header's");
  const report::CsvTable back = report::parse_csv(t.to_string(), "fuzz-roundtrip.csv");
  require(back.header() == t.header() && back.rows() == t.rows(), "CSV write-then-read changed a cell");
}

// Output cells (frames × dofs) a stream of each format can physically carry per input byte; a probe
// that accepts more trusted its header. bapindex stores every value in at least one bit (packed b = 1);
// mpeg4's FBA coder ends every frame with a 2-bit flush and a frame holds at most 1024 dofs; the range
// coder narrows by at least 16382/16383 per symbol (about 11,000 symbols a bit, 40 bits of slack per
// segment). A fixed allowance covers tiny streams.
inline std::uint64_t max_cells_per_byte(const std::string& codec) {
  if (codec == "bapindex") return 16;
  if (codec == "mpeg4") return 4 * 1024;
  if (codec == "mpeg4-fast") return std::uint64_t{1} << 17;
  // bounded-rans (FORMAT.md): ≤ 6000 values a rANS byte plus 2^18 a segment of ≥ 67 bytes, < 10,000 a byte.
  if (codec == "bounded-rans") return 16384;
  // bounded-pack (FORMAT.md, version 3): a block of K ≤ 64 frames may be empty (packed width rows of
  // 0 bits) but costs its 4-byte offset, and m ≤ 1024: ≤ 64·1024 / 4 = 16384 cells a byte.
  if (codec == "bounded-pack") return 16384;
  // Peers (codecs/peers/FORMAT.md): zstd's RLE blocks give 128 KiB from 4 bytes (≤ 2^15 int16 cells a
  // byte); LZMA2 stays under 8,192 raw bytes a byte; zfp spends ≥ 1 bit per 4×4 block (128 cells a
  // byte); a one-symbol rANS stream costs no bits and brotli repeats a match for megabytes, so only the container's 2^24-cell cap bounds it.
  if (codec == "quant-zstd") return std::uint64_t{1} << 15;
  if (codec == "quant-xz") return std::uint64_t{1} << 13;
  if (codec == "quant-rans" || codec == "quant-brotli") return std::uint64_t{1} << 18;
  if (codec == "zfp") return 128;
  return 64;
}
inline constexpr std::uint64_t kCellAllowance = 1 << 16;

// Streams that may legitimately declare more cells than this are probed but not decoded by the
// fuzzer: decoding them is linear in the output and would only make the run slow.
inline constexpr std::uint64_t kMaxFuzzDecodeCells = std::uint64_t{1} << 22;

// A usage error here would mean the decoder blames its caller for what is in the stream.
inline void decode_once(const Codec& codec, std::span<const std::byte> bytes) try {
  const std::string name = codec.name();
  const StreamInfo info = codec.stream_info(bytes, "fuzz.bin");
  require(info.frames >= 1 && info.dofs >= 1, "probe accepted a stream with no frames or no dofs");
  require(std::isfinite(info.fps) && info.fps > 0, "probe accepted a bad fps");
  const auto frames = static_cast<std::uint64_t>(info.frames), dofs = static_cast<std::uint64_t>(info.dofs);
  const std::uint64_t limit = max_cells_per_byte(name) * bytes.size() + kCellAllowance;
  require(dofs <= limit && frames <= limit / dofs,  // no overflow: frames × dofs ≤ limit
          name + " probe accepted " + std::to_string(frames) + "×" + std::to_string(dofs) + " from " +
              std::to_string(bytes.size()) + " bytes: it trusts the header");
  if (frames * dofs > kMaxFuzzDecodeCells) return;
  MotionMatrix X(info.frames, info.dofs);
  codec.decode(bytes, X, "fuzz.bin");
  (void)codec.decode_working_bytes(bytes);
} catch (const UsageError& e) {
  throw HarnessFailure(std::string("decoder raised a usage error on stream input: ") + e.what());
}

// The containers end in a 4-byte XXH32 of everything before it. A mutated input would almost never
// pass it, so each input is decoded twice: as given, and with the trailer recomputed, which lets
// the fuzzer reach the body. The first attempt's rejection is expected and ignored.
inline void fuzz_decoder(const std::string& codec_name, Bytes in) {
  const auto codec = find_codec(codec_name).create({});
  const auto bytes = as_bytes(in);
  try {
    decode_once(*codec, bytes);
  } catch (const InputError&) {
  }
  if (bytes.size() <= 4) return;
  std::vector<std::byte> fixed(bytes.begin(), bytes.end());
  const std::uint32_t sum = container_checksum(std::span(fixed).first(fixed.size() - 4));
  std::memcpy(fixed.data() + fixed.size() - 4, &sum, 4);
  decode_once(*codec, fixed);
}

// Empty when the target can run; otherwise why not (a codec still registered as a placeholder).
inline std::string codec_unavailable(const std::string& codec_name) {
  try {
    (void)find_codec(codec_name).create({});
    return {};
  } catch (const UsageError& e) {
    return e.what();
  }
}

struct Target {
  std::string name;  // also the folder under corpus/ and regressions/
  std::function<void(Bytes)> run;
  std::function<std::string()> unavailable = [] { return std::string(); };
};

// The input formats, then one decoder target per registered codec (its folder's name is the codec's).
inline const std::vector<Target>& targets() {
  static const std::vector<Target> t = [] {
    std::vector<Target> out = {{"asf", fuzz_asf}, {"amc", fuzz_amc}, {"bvh", fuzz_bvh}, {"csv", fuzz_csv}};
    for (const auto& e : codec_registry()) {
      const std::string name = e.name;
      out.push_back({name, [name](Bytes in) { fuzz_decoder(name, in); }, [name] { return codec_unavailable(name); }});
    }
    return out;
  }();
  return t;
}

inline const Target* find_target(std::string_view name) {
  for (const auto& t : targets())
    if (name == t.name) return &t;
  return nullptr;
}

}  // namespace bap::fuzz
