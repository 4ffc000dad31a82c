#pragma once
// The upper vector state a thread is left in, through XGETBV(1) (XINUSE: the register components not
// in their initial state). Code that returns with the upper halves of ymm0-15/zmm0-15 dirty (a
// 256/512-bit loop without vzeroupper) slows the SSE (non-VEX) code that runs after it in the same
// thread, which merges into those halves: on this project's Zen 5 VM the mpeg4 decoder by 1.6x after
// libxxhash's AVX-512 XXH3 (docs/results/duet.md).
#include <cstdint>

#include "base/arch.h"

#if BAP_ARCH_X86_64
#include <cpuid.h>

namespace bap::test {

// YMM_Hi128 and ZMM_Hi256. Not Hi16_ZMM (bit 7): glibc's EVEX string functions use ymm16-31, which
// need no vzeroupper and which no SSE instruction reads.
constexpr std::uint64_t kUpperState = (1u << 2) | (1u << 6);

inline bool have_xinuse() {
  unsigned a, b, c, d;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & bit_OSXSAVE) || !(c & bit_AVX)) return false;
  if (!__get_cpuid_count(0xd, 1, &a, &b, &c, &d)) return false;
  return (a & (1u << 2)) != 0;  // XGETBV with ECX = 1
}

inline std::uint64_t xinuse() {
  std::uint32_t lo, hi;
  asm volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(1));
  return (std::uint64_t{hi} << 32) | lo;
}

// vzeroupper (only where have_xinuse(), which implies AVX): a clean start for the code under test.
__attribute__((target("avx"))) inline void clear_upper_state() { asm volatile("vzeroupper"); }

// A 256-bit VEX write with non-zero upper bits, left dirty on purpose, then cleared: the probe's own check.
__attribute__((target("avx"))) inline std::uint64_t xinuse_after_dirtying() {
  asm volatile("vpcmpeqd %%ymm0, %%ymm0, %%ymm0" ::: "xmm0");
  const std::uint64_t in_use = xinuse();
  asm volatile("vzeroupper");
  return in_use;
}

}  // namespace bap::test
#endif
