// The stripe state's finish, on libxxhash's own scalar steps (XXH_INLINE_ALL exposes them in this
// file only), so it cannot drift from the library's XXH3_64bits.
#include "codecs/common/xxh3_stripes.h"

#include <algorithm>
#include <cstring>

#include "base/checksum.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace bap {

static_assert(XXH_SECRET_DEFAULT_SIZE == 192 && XXH_STRIPE_LEN == Xxh3Stripes::kStripeBytes);
static_assert(XXH3_MIDSIZE_MAX + 1 == Xxh3Stripes::kMinBytes);
static_assert(XXH_SECRET_DEFAULT_SIZE - XXH_STRIPE_LEN == Xxh3Stripes::kScrambleSecret);

Xxh3Stripes::Xxh3Stripes(std::span<const std::byte> bytes)
    : data(bytes.data()), len(bytes.size()), stripes(bytes.size() >= kMinBytes ? (bytes.size() - 1) / kStripeBytes : 0) {
  const std::uint64_t init[8] = XXH3_INIT_ACC;
  std::memcpy(acc, init, sizeof acc);
  std::memset(pending, 0, sizeof pending);
}

const std::uint8_t* Xxh3Stripes::secret() { return XXH3_kSecret; }

void Xxh3Stripes::accumulate(std::size_t count) {
  for (std::size_t i = 0; i < 8; ++i) acc[i ^ 1] += pending[i];
  std::memset(pending, 0, sizeof pending);
  const auto* in = reinterpret_cast<const std::uint8_t*>(data);
  for (const std::size_t end = next + std::min(count, stripes - next); next < end; ++next) {
    XXH3_accumulate_512_scalar(acc, in + next * kStripeBytes, XXH3_kSecret + 8 * (next % kStripesPerBlock));
    if (next % kStripesPerBlock == kStripesPerBlock - 1) XXH3_scrambleAcc_scalar(acc, XXH3_kSecret + kScrambleSecret);
  }
}

std::uint64_t Xxh3Stripes::digest() {
  if (next == 0) return xxh3_64(std::span(data, len));
  accumulate(stripes - next);
  const auto* in = reinterpret_cast<const std::uint8_t*>(data);
  XXH3_accumulate_512_scalar(acc, in + len - XXH_STRIPE_LEN,
                             XXH3_kSecret + XXH_SECRET_DEFAULT_SIZE - XXH_STRIPE_LEN - XXH_SECRET_LASTACC_START);
  return XXH3_mergeAccs(acc, XXH3_kSecret + XXH_SECRET_MERGEACCS_START, static_cast<std::uint64_t>(len) * XXH_PRIME64_1);
}

}  // namespace bap
