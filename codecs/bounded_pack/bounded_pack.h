#pragma once
// bounded-pack: bounded-rans's guarantee (lever-arm steps, FK-verified scale,
// per-column order-1/2 prediction) with the residuals stored at a fixed bit
// width per column per block of K frames, so the decoder is an unpack, an add
// and a float conversion, and any pose is one block's work. Container:
// codecs/bounded_pack/FORMAT.md.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "codecs/bounded/bounded.h"
#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::bounded_pack {

using bounded::DecodePath; // avx512 here needs VBMI as well
                           // (decode_path_supported)
using bounded::Predictor;

struct Params {
  double max_error_cm = 0.5; // guaranteed bound on every joint's distance to
                             // the original, every frame
  int block = 16;            // K, frames per block (the sampling unit)
  Predictor predictor = Predictor::automatic; // per column over the stream
  bool verify = true;
  bool narrow = true; // per block, residual ranges narrowed where FK allows (encoder only)
  DecodePath decoder = DecodePath::automatic;
};

struct EncodeReport {
  double bound_cm = 0, measured_max_cm = 0, final_scale = 0, bound_scale = 0;
  int search_steps = 0;
  std::size_t order2_columns = 0, columns = 0;
  std::size_t residual_bytes = 0; // the packed rows after each block's first
  std::size_t base_bytes = 0;     // each block's first row
  std::size_t width_bytes = 0;    // the blocks' width rows
  // What a patched (PFOR-style) escape would save: per block column, the best
  // narrower width with each value that does not fit stored apart at 8 bits of
  // position plus the full width.
  std::size_t escape_saving_bytes = 0;
  std::uint64_t narrowed = 0, narrow_tried = 0; // one-bit block-column narrowings kept, tried
};

Encoded encode(const Motion &m, const Params &p,
               EncodeReport *report = nullptr);
StreamInfo stream_info(std::span<const std::byte> bytes, const std::string &file);
// UsageError when `path` names an instruction set this CPU lacks.
void decode(std::span<const std::byte> bytes, MotionMatrix &out,
            const std::string &file, DecodePath path = DecodePath::automatic);
DecodePath best_decode_path();
bool decode_path_supported(DecodePath p); // avx512: F, BW, VL and VBMI

// Single poses of a validated stream: the open checks everything decode checks
// (checksum included); each sample then unpacks rows f..t of t's block only (f
// = the block's first frame).
std::unique_ptr<PoseSampler>
open_sampler(std::span<const std::byte> bytes, const std::string &file,
             DecodePath path = DecodePath::automatic);

inline constexpr std::uint32_t kMagic = 0x314B5042u; // "BPK1"

} // namespace bap::bounded_pack
