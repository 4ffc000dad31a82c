#include "codecs/common/checksum.h"

#include <xxhash.h>

namespace bap {

std::uint32_t checksum32(std::span<const std::byte> bytes, std::uint32_t seed) {
  return XXH32(bytes.data(), bytes.size(), seed);
}
std::uint64_t hash64(std::span<const std::byte> bytes, std::uint64_t seed) {
  return XXH64(bytes.data(), bytes.size(), seed);
}
std::uint64_t hash64(std::string_view text, std::uint64_t seed) { return XXH64(text.data(), text.size(), seed); }

}  // namespace bap
