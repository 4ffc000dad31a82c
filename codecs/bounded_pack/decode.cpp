// The decoder: per block, the widths, the first row, then rows of fixed-width
// residuals; the kernel chosen at run time, the scalar one where a SIMD load
// would pass the stream's end.
#include <fmt/format.h>

#include <cstring>

#include "codecs/bounded/impl/decoder.h"
#include "codecs/bounded_pack/bounded_pack.h"
#include "codecs/bounded_pack/impl/format.h"
#include "codecs/bounded_pack/impl/kernels.h"
#include "base/arch.h"
#include "base/error.h"

namespace bap::bounded_pack {
namespace {

using namespace impl;

// The SIMD unpack loops are built for their architecture only (CMake leaves the others out).
BlockKernel kernel_for(DecodePath path) {
#if BAP_ARCH_X86_64
  if (path == DecodePath::avx512) return decode_block_avx512;
  if (path == DecodePath::avx2) return decode_block_avx2;
#elif BAP_ARCH_AARCH64
  if (path == DecodePath::neon) return decode_block_neon;
#else
  (void)path;
#endif
  return decode_block_scalar;
}

DecodePath resolve(DecodePath path) {
  if (!bounded_pack::decode_path_supported(path))
    throw UsageError(fmt::format(
        "bounded-pack: decoder={} needs an instruction set this CPU lacks",
        bounded::decode_path_name(path)));
  return path == DecodePath::automatic ? bounded_pack::best_decode_path()
                                       : path;
}

// Rows 0..last of block b by kernel k; a SIMD kernel runs on a zero-padded copy
// of the block where its over-read would pass the stream's end (the scalar one
// reads at most 3 bytes on, into the trailer).
void run_block(const Header &h, const StreamPlan &plan,
               std::span<const std::byte> bytes, std::uint32_t b, BlockKernel k,
               std::uint32_t last, std::uint32_t from, float *out,
               BlockState &st, std::vector<std::byte> &pad) {
  const std::size_t begin = h.payload_at + h.block_at[b];
  const std::size_t end =
      h.payload_at + (b + 1 < h.blocks ? h.block_at[b + 1] : h.payload_bytes);
  if (k == decode_block_scalar || end + kSimdOverread <= bytes.size())
    return k(plan, bytes.data() + begin, last, from, out, st);
  pad.assign(end - begin + kSimdOverread, std::byte{0});
  std::memcpy(pad.data(), bytes.data() + begin, end - begin);
  k(plan, pad.data(), last, from, out, st);
}

std::uint32_t lanes_of(BlockKernel k) {
#if BAP_ARCH_X86_64
  return k == decode_block_avx512 ? 16 : k == decode_block_avx2 ? 4 : 0;
#elif BAP_ARCH_AARCH64
  return k == decode_block_neon ? 4 : 0;
#else
  (void)k;
  return 0;
#endif
}

} // namespace

DecodePath best_decode_path() {
#if BAP_ARCH_X86_64
  return have_avx512_vbmi()           ? DecodePath::avx512
         : bounded::impl::have_avx2() ? DecodePath::avx2
                                      : DecodePath::scalar;
#elif BAP_ARCH_AARCH64
  return DecodePath::neon;
#else
  return DecodePath::scalar;
#endif
}

bool decode_path_supported(DecodePath p) {
#if BAP_ARCH_X86_64
  return p == DecodePath::avx512 ? have_avx512_vbmi()
                                 : bounded::decode_path_supported(p);
#elif BAP_ARCH_AARCH64
  return p == DecodePath::scalar || p == DecodePath::neon || p == DecodePath::automatic;
#else
  return p == DecodePath::scalar || p == DecodePath::automatic;
#endif
}

StreamInfo stream_info(std::span<const std::byte> bytes, const std::string &file) {
  return bounded::impl::stream_info_of("bounded-pack", bytes, parse_header(bytes, file));
}

void decode(std::span<const std::byte> bytes, MotionMatrix &out,
            const std::string &file, DecodePath path) {
  const BlockKernel simd = kernel_for(resolve(path));
  const Header h = parse_header(bytes, file);
  if (out.rows() != static_cast<Eigen::Index>(h.frames) ||
      out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(
        fmt::format("bounded-pack: output is {}×{} but {} holds {}×{}",
                    out.rows(), out.cols(), file, h.frames, h.dofs));
  const StreamPlan plan(h, lanes_of(simd));
  BlockState st(plan, lanes_of(simd));
  std::vector<std::byte> pad;
  for (std::uint32_t b = 0; b < h.blocks; ++b)
    run_block(h, plan, bytes, b, simd, h.rows(b) - 1, 0,
              out.data() + std::size_t{h.first_frame(b)} * h.dofs, st, pad);
}

namespace {

// One block's work a pose; the stream, its plan and the scratch live as long as
// the sampler.
class BlockSampler final : public PoseSampler {
public:
  BlockSampler(std::span<const std::byte> b, const std::string &file,
               DecodePath path)
      : bytes_(b), h_(parse_header(b, file)), simd_(kernel_for(resolve(path))),
        plan_(h_, lanes_of(simd_)), st_(plan_, lanes_of(simd_)) {}
  Eigen::Index frames() const override { return h_.frames; }
  Eigen::Index dofs() const override { return h_.dofs; }
  void sample(Eigen::Index t, std::span<float> pose) override {
    check_sample_args(t, pose, frames(), dofs());
    const auto at = static_cast<std::uint32_t>(t);
    const std::uint32_t row = at % h_.block;
    run_block(h_, plan_, bytes_, at / h_.block, simd_, row, row, pose.data(),
              st_, pad_);
  }

private:
  std::span<const std::byte> bytes_;
  Header h_;
  BlockKernel simd_;
  StreamPlan plan_;
  BlockState st_;
  std::vector<std::byte> pad_;
};

} // namespace

std::unique_ptr<PoseSampler> open_sampler(std::span<const std::byte> bytes,
                                          const std::string &file,
                                          DecodePath path) {
  return std::make_unique<BlockSampler>(bytes, file, path);
}

} // namespace bap::bounded_pack
