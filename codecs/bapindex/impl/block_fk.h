#pragma once
// DEF (eq. 8) of a reconstruction by the cached FK of cached_fk.h, run on blocks of kFkLanes
// frames at once in structure-of-arrays form, so each bone's arithmetic vectorises across frames.
// The baseline, AVX2 and AVX-512 builds of the kernel do the same IEEE operations per frame in the
// same order (no FMA contraction: see codecs/CMakeLists.txt), so they agree bit for bit.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codecs/bapindex/bapindex.h"

namespace bap::bapindex::impl {

inline constexpr std::size_t kFkLanes = 8;

struct FkBone {
  int parent = -1;  // index into FkModel::bones (parents come first); -1: the root
  int rotations = 0;
  int rot_axis[3] = {0, 0, 0};
  std::uint32_t rot_col[3] = {0, 0, 0};     // motion column (the original's sin, cos)
  std::uint32_t rot_stream[3] = {0, 0, 0};  // stream column (X̂, and the FDF test)
  int translations = 0;
  int tr_axis[3] = {0, 0, 0};
  std::uint32_t tr_stream[3] = {0, 0, 0};
  double D[9] = {};  // C⁻¹_parent · C (root: C), row-major
  bool identity = false;  // D = I exactly: Q_parent · D is Q_parent
  double o[3] = {};  // C⁻¹ · length · direction
  std::size_t needs_cols = 0;  // exact (the original's pose) when needs_cols ≤ FDF
  bool has_children = false;   // else only its position is needed (a leaf)
};

struct FkModel {
  std::size_t n = 0, m = 0, blocks = 0;  // blocks = ⌈n / kFkLanes⌉
  std::vector<FkBone> bones;             // parents first
  double root_position[3] = {0, 0, 0};
  // The original, per block, bone and frame lane: Q = R·C (9) then the joint position (3):
  // [block][bone][12][lane]. Lanes past the last frame repeat it.
  std::vector<double> original;
  // sin, cos of the original's angles in radians: [block][motion column][2][lane].
  std::vector<double> original_sc;
};

// Which build of the kernel runs; automatic: the widest this CPU runs.
bool fk_path_supported(DecoderPath p);
DecoderPath resolve_fk_path(DecoderPath p);  // UsageError if unsupported

// Σ over frames and joints of ‖p − p̂‖, and the largest term, for X̂ (n × m, row-major, stream
// column order) whose stream columns [0, fdf) equal the original's. Exact joints add 0.
struct FkError {
  double sum = 0, max = 0;
};
struct FkScratch {  // per thread
  std::vector<double> work;         // each computed bone's block, [bone][12][lane]
  std::vector<const double*> node;  // each bone's current block: its own or the original's
  std::vector<double> columns;      // the AVX-512 loop's X̂ of a block, [column][lane]
};
FkError block_fk_error(const FkModel& model, const float* xhat, std::size_t fdf, DecoderPath path, FkScratch& scratch);

// sin and cos of kFkLanes angles in degrees (the kernel's, for its tests): the angle is reduced by
// multiples of 90° exactly, then fdlibm's kernel polynomials on [−45°, 45°] (within 1 ulp).
void sincos_degrees(const double* deg, double* s, double* c);

}  // namespace bap::bapindex::impl
