#include "base/checksum.h"

#include "base/arch.h"

#if BAP_ARCH_X86_64
#include <immintrin.h>
#include <xxh_x86dispatch.h>  // XXH3's AVX-512, AVX2 or SSE2 loop, chosen at run time
#endif
#include <xxhash.h>

namespace bap {
namespace {

#if BAP_ARCH_X86_64
// Debian's libxxhash 0.8.1 returns from its AVX2/AVX-512 XXH3 loops without a vzeroupper. The dirty
// upper register state then stays with the thread and slows whatever SSE (non-VEX) code runs next,
// e.g. the mpeg4 decoder by 1.6x on this Zen 5 VM (docs/results/duet.md), until something clears it.
__attribute__((target("avx"))) void clear_upper_avx() { _mm256_zeroupper(); }
void clear_upper() {
  static const bool avx = __builtin_cpu_supports("avx");  // vzeroupper faults on a CPU without AVX
  if (avx) clear_upper_avx();
}
#endif

}  // namespace

std::uint32_t checksum32(std::span<const std::byte> bytes, std::uint32_t seed) {
  return XXH32(bytes.data(), bytes.size(), seed);
}
std::uint32_t checksum_xxh3_32(std::span<const std::byte> bytes) { return static_cast<std::uint32_t>(xxh3_64(bytes)); }
std::uint64_t xxh3_64(std::span<const std::byte> bytes) {
#if BAP_ARCH_X86_64
  const std::uint64_t h = XXH3_64bits_dispatch(bytes.data(), bytes.size());
  clear_upper();
  return h;
#else
  return XXH3_64bits(bytes.data(), bytes.size());  // NEON on aarch64, built into libxxhash
#endif
}
std::uint64_t hash64(std::span<const std::byte> bytes, std::uint64_t seed) {
  return XXH64(bytes.data(), bytes.size(), seed);
}
std::uint64_t hash64(std::string_view text, std::uint64_t seed) { return XXH64(text.data(), text.size(), seed); }

}  // namespace bap
