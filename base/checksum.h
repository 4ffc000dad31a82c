#pragma once
// Checksums and hashes from Debian's libxxhash.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace bap {

// XXH32 over the bytes: the trailer checksum of every container.
std::uint32_t checksum32(std::span<const std::byte> bytes, std::uint32_t seed = 0);
// The low 32 bits of XXH3-64 (seed 0): the .bai v2 trailer. Several times faster than XXH32 on
// this size of input; libxxhash's x86 dispatch picks its AVX-512, AVX2 or SSE2 loop at run time.
std::uint32_t checksum_xxh3_32(std::span<const std::byte> bytes);
// All 64 bits of that XXH3 (seed 0).
std::uint64_t xxh3_64(std::span<const std::byte> bytes);
// XXH64, e.g. for skeleton hashes.
std::uint64_t hash64(std::span<const std::byte> bytes, std::uint64_t seed = 0);
std::uint64_t hash64(std::string_view text, std::uint64_t seed = 0);

}  // namespace bap
