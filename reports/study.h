#pragma once
// Plain results of one clip at one frame rate, as the tables need them. The runner fills these in;
// the table builders only read them (reports/ knows nothing of codecs).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"

namespace bap::report {

struct WnicFigure {
  double bandwidth_bps = 0;
  std::string bandwidth_label;  // "128kbps"
  double energy_mJ = 0;
  bool realtime = true;         // S/B ≤ T
  std::string source;           // Provenance label: modeled:wnic:eq10 ...
};

struct StreamFigures {
  std::string codec;   // "mpeg4", "bapindex"
  std::string params;  // Codec::describe()
  std::size_t bytes = 0;   // the real encoded size
  double def = 0, def_cm = 0, max_error_cm = 0;  // eq. 8, length units and cm
  std::vector<WnicFigure> wnic;
};

struct DecodeCost {
  Measurement cycles_per_frame, instructions_per_frame, energy_per_frame_J, ns_per_frame;
  std::vector<Measurement> bus;  // modeled bus energies (mJ per decode of the clip): mw, cm, mg, total
  std::size_t reps = 0;
  double ns_per_call_median = 0, ns_per_call_min = 0, ns_per_call_max = 0;  // steady_clock, per decode
  std::size_t values_per_call = 0;
};

struct Timing {
  double median_ms = 0, min_ms = 0;
  std::size_t reps = 0;
  std::string meter = "steady_clock";
};

struct QcpChoice {
  bool searched = false;
  bool feasible = false;   // some grid point met T ≤ f·4mn (eq. 6)
  int fdf = 0, nd = 0, bits = 8;
  bool packed = false;
  std::size_t bytes = 0;   // the real file size at this point
  double def = 0, def_cm = 0, max_error_cm = 0;
  std::size_t grid_points = 0;
};

struct GridCell {
  int fdf = 0, nd = 0, bits = 8;
  bool packed = false;
  std::size_t size_bytes = 0;  // T of eq. 2–4 (with the format's c1), the model the search minimises
  std::size_t file_bytes = 0;  // the real file size at this point
  double def = 0, max_error = 0;
  bool feasible = false;
};

struct CurveCell {
  double f = 0;
  bool feasible = false;
  int fdf = 0, nd = 0;
  std::size_t file_bytes = 0;
  double def = 0;
};

struct ClipStudy {
  std::string motion, clip, source, asf;
  std::size_t frames = 0, dofs = 0;
  double fps = 0, source_fps = 0, duration_s = 0;
  std::size_t raw_bytes = 0;
  double metres_per_unit = 0;

  StreamFigures mpeg4, bai_fdf0, bai_fdf6;  // Table 1 (b = 8, nd = n − 1)

  double f = 0;                   // MPEG-4 bytes / raw bytes
  std::size_t budget_bytes = 0;   // ⌊f·4mn⌋
  QcpChoice bai8, bai_packed, bai_closed;  // Table 2: b = 8; packed b ∈ {4..8}; b = 8 closed-loop
  StreamFigures bai8_stream, bai_packed_stream, bai_closed_stream;
  DecodeCost mpeg4_decode, bai8_decode, bai_packed_decode, bai_closed_decode;

  Timing bai_encode, qcp_search, mpeg4_encode;  // Table 3

  int nd_step = 1;
  std::vector<GridCell> grid8;     // Fig. 4 (DEF) and Fig. 6 (T) over FDF × nd, b = 8
  std::vector<CurveCell> curve;    // Fig. 5: DEF against T, sweeping f
  std::vector<CurveCell> curve_closed;  // the same for closed-loop BAP-Indexing (empty: --no-closed-loop)
};

}  // namespace bap::report
