// Run-time choice of the decoder loop: on x86-64 cpuid (through __builtin_cpu_supports, which also
// checks that the OS saves the AVX/AVX-512 register state) picks the widest path this CPU runs; on
// aarch64 NEON (Advanced SIMD) is part of the base architecture, so auto is always neon.
#include <fmt/format.h>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/arch.h"
#include "base/error.h"

namespace bap::bapindex {

const char* decoder_path_name(DecoderPath p) {
  switch (p) {
    case DecoderPath::scalar: return "scalar";
    case DecoderPath::avx2: return "avx2";
    case DecoderPath::avx512: return "avx512";
    case DecoderPath::neon: return "neon";
    case DecoderPath::automatic: break;
  }
  return "auto";
}

DecoderPath parse_decoder_path(const std::string& s) {
  if (s == "auto") return DecoderPath::automatic;
  if (s == "scalar") return DecoderPath::scalar;
  if (s == "avx2") return DecoderPath::avx2;
  if (s == "avx512") return DecoderPath::avx512;
  if (s == "neon") return DecoderPath::neon;
  throw UsageError(fmt::format("bapindex: unknown decoder '{}' (scalar, avx2, avx512, neon or auto)", s));
}

std::vector<std::string> decoder_path_names() { return decoder_loops_of_this_build(); }

bool decoder_path_supported(DecoderPath p) {
  switch (p) {
    case DecoderPath::avx2: return impl::cpu_has_avx2();
    case DecoderPath::avx512: return impl::cpu_has_avx512vbmi();
    case DecoderPath::neon: return impl::cpu_has_neon();
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return true;
}

DecoderPath resolve_decoder_path(DecoderPath p) {
  if (p == DecoderPath::automatic) return impl::best_decoder_path();
  if (!decoder_path_supported(p))
    throw UsageError(fmt::format("bapindex: decoder {} needs {}, which this CPU lacks (available: {})",
                                 decoder_path_name(p), impl::decoder_path_needs(p),
                                 decoder_path_name(impl::best_decoder_path())));
  return p;
}

namespace impl {

const char* decoder_path_needs(DecoderPath p) {
  switch (p) {
    case DecoderPath::avx2: return "AVX2 (an x86-64 build on an AVX2 CPU)";
    case DecoderPath::avx512: return "AVX-512 F/BW/VL/VBMI (an x86-64 build on such a CPU)";
    case DecoderPath::neon: return "NEON (an aarch64 build)";
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return "nothing";
}

bool cpu_has_avx2() {
#if BAP_ARCH_X86_64
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
#else
  return false;
#endif
}

bool cpu_has_avx512vbmi() {
#if BAP_ARCH_X86_64
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vbmi") && cpu_has_avx2();
  return yes;
#else
  return false;
#endif
}

bool cpu_has_neon() { return BAP_ARCH_AARCH64 != 0; }

DecoderPath best_decoder_path() {
  if (cpu_has_neon()) return DecoderPath::neon;
  if (cpu_has_avx512vbmi()) return DecoderPath::avx512;
  if (cpu_has_avx2()) return DecoderPath::avx2;
  return DecoderPath::scalar;
}

SegmentKernel kernel_for(DecoderPath p) {
  switch (resolve_decoder_path(p)) {
#if BAP_ARCH_X86_64
    case DecoderPath::avx512: return decode_segment_avx512;
    case DecoderPath::avx2: return decode_segment_avx2;
#elif BAP_ARCH_AARCH64
    case DecoderPath::neon: return decode_segment_neon;
#endif
    default: break;  // scalar; a path this build lacks was refused above
  }
  return decode_segment_scalar;
}

bool is_avx512_kernel(SegmentKernel k) {
#if BAP_ARCH_X86_64
  return k == decode_segment_avx512;
#else
  (void)k;
  return false;
#endif
}

}  // namespace impl
}  // namespace bap::bapindex
