#pragma once
// Checksums and hashes from Debian's libxxhash.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace bap {

// XXH32 over the bytes: the trailer checksum of every container.
std::uint32_t checksum32(std::span<const std::byte> bytes, std::uint32_t seed = 0);
// XXH64, e.g. for skeleton hashes.
std::uint64_t hash64(std::span<const std::byte> bytes, std::uint64_t seed = 0);
std::uint64_t hash64(std::string_view text, std::uint64_t seed = 0);

}  // namespace bap
