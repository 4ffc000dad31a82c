#pragma once
// The target architecture, for the few places that choose code by it: the AVX2/AVX-512 files and
// cpuid dispatch exist on x86-64 only, the NEON files on aarch64 only, the scalar reference
// everywhere (CMake leaves *_avx2.cpp/*_avx512.cpp and *_neon.cpp out of the other builds).
#if defined(__x86_64__)
#define BAP_ARCH_X86_64 1
#else
#define BAP_ARCH_X86_64 0
#endif
#if defined(__aarch64__)
#define BAP_ARCH_AARCH64 1
#else
#define BAP_ARCH_AARCH64 0
#endif

#include <string>
#include <vector>

namespace bap {

// The decoder loops a codec with SIMD decoders has in this build, scalar first (the decoder
// option's choices and the entry's DecoderChoice paths); which of them this CPU runs is the codec's.
inline std::vector<std::string> decoder_loops_of_this_build() {
#if BAP_ARCH_X86_64
  return {"scalar", "avx2", "avx512"};
#elif BAP_ARCH_AARCH64
  return {"scalar", "neon"};
#else
  return {"scalar"};
#endif
}

}  // namespace bap
