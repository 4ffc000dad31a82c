// Run-time choice of the decoder loop: cpuid (through __builtin_cpu_supports, which also checks
// that the OS saves the AVX/AVX-512 register state) picks the widest path this CPU runs.
#include <fmt/format.h>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/common/error.h"

namespace bap::bapindex {

const char* decoder_path_name(DecoderPath p) {
  switch (p) {
    case DecoderPath::scalar: return "scalar";
    case DecoderPath::avx2: return "avx2";
    case DecoderPath::avx512: return "avx512";
    case DecoderPath::automatic: break;
  }
  return "auto";
}

DecoderPath parse_decoder_path(const std::string& s) {
  if (s == "auto") return DecoderPath::automatic;
  if (s == "scalar") return DecoderPath::scalar;
  if (s == "avx2") return DecoderPath::avx2;
  if (s == "avx512") return DecoderPath::avx512;
  throw UsageError(fmt::format("bapindex: unknown decoder '{}' (scalar, avx2, avx512 or auto)", s));
}

bool decoder_path_supported(DecoderPath p) {
  switch (p) {
    case DecoderPath::avx2: return impl::cpu_has_avx2();
    case DecoderPath::avx512: return impl::cpu_has_avx512vbmi();
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return true;
}

DecoderPath resolve_decoder_path(DecoderPath p) {
  if (p == DecoderPath::automatic) return impl::best_decoder_path();
  if (!decoder_path_supported(p))
    throw UsageError(fmt::format("bapindex: decoder {} needs {}, which this CPU lacks (available: {})",
                                 decoder_path_name(p), p == DecoderPath::avx2 ? "AVX2" : "AVX-512 F/BW/VL/VBMI",
                                 decoder_path_name(impl::best_decoder_path())));
  return p;
}

namespace impl {

bool cpu_has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

bool cpu_has_avx512vbmi() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vbmi") && cpu_has_avx2();
  return yes;
}

DecoderPath best_decoder_path() {
  if (cpu_has_avx512vbmi()) return DecoderPath::avx512;
  if (cpu_has_avx2()) return DecoderPath::avx2;
  return DecoderPath::scalar;
}

SegmentKernel kernel_for(DecoderPath p) {
  switch (resolve_decoder_path(p)) {
    case DecoderPath::avx512: return decode_segment_avx512;
    case DecoderPath::avx2: return decode_segment_avx2;
    case DecoderPath::scalar:
    case DecoderPath::automatic: break;
  }
  return decode_segment_scalar;
}

}  // namespace impl
}  // namespace bap::bapindex
