#include "base/checksum.h"

#include "base/arch.h"

#if BAP_ARCH_X86_64
#include <xxh_x86dispatch.h>  // XXH3's AVX-512, AVX2 or SSE2 loop, chosen at run time
#endif
#include <xxhash.h>

namespace bap {

std::uint32_t checksum32(std::span<const std::byte> bytes, std::uint32_t seed) {
  return XXH32(bytes.data(), bytes.size(), seed);
}
std::uint32_t checksum_xxh3_32(std::span<const std::byte> bytes) { return static_cast<std::uint32_t>(xxh3_64(bytes)); }
std::uint64_t xxh3_64(std::span<const std::byte> bytes) {
#if BAP_ARCH_X86_64
  return XXH3_64bits_dispatch(bytes.data(), bytes.size());
#else
  return XXH3_64bits(bytes.data(), bytes.size());  // NEON on aarch64, built into libxxhash
#endif
}
std::uint64_t hash64(std::span<const std::byte> bytes, std::uint64_t seed) {
  return XXH64(bytes.data(), bytes.size(), seed);
}
std::uint64_t hash64(std::string_view text, std::uint64_t seed) { return XXH64(text.data(), text.size(), seed); }

}  // namespace bap
