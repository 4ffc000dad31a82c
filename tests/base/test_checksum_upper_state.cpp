// The XXH3 checksum must hand its caller a clean upper vector state (tests/upper_state.h): Debian's
// libxxhash 0.8.1 returns from its AVX2/AVX-512 XXH3 loops without a vzeroupper, and the dirty state
// slowed every SSE decoder timed after a BAP-Indexing scalar/AVX2 or bounded-pack decode.
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/checksum.h"
#include "upper_state.h"

#if BAP_ARCH_X86_64
using namespace bap::test;

TEST_CASE("XGETBV(1) sees a dirty upper state and vzeroupper's clean one", "[checksum]") {
  if (!have_xinuse()) {
    WARN("this CPU or OS has no XGETBV(1): the upper state is not checked");
    return;
  }
  CHECK((xinuse_after_dirtying() & (1u << 2)) != 0);
  CHECK((xinuse() & kUpperState) == 0);
}

TEST_CASE("XXH3 checksums leave the upper vector state clean", "[checksum]") {
  if (!have_xinuse()) {
    WARN("this CPU or OS has no XGETBV(1): the upper state is not checked");
    return;
  }
  // Long enough for XXH3's long-input loop (over 240 bytes), the one the dispatch vectorises.
  std::vector<std::byte> bytes(64 * 1024);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::byte>(i * 131 + 7);
  volatile std::uint64_t sink = bap::xxh3_64(bytes);
  const std::uint64_t after_xxh3 = xinuse();
  sink = bap::checksum_xxh3_32(bytes);
  const std::uint64_t after_checksum = xinuse();
  (void)sink;
  CHECK((after_xxh3 & kUpperState) == 0);
  CHECK((after_checksum & kUpperState) == 0);
}
#endif
