#include "bench/runner/traffic.h"

#include "codecs/bapindex/decode_traffic.h"
#include "codecs/mpeg4/decode_traffic.h"

namespace bap::bench {

std::optional<DecodeTraffic> count_decode_traffic(const std::string& codec, std::span<const std::byte> bytes,
                                                  MotionMatrix& out, const std::string& file) {
  if (codec == "mpeg4" || codec == "mpeg4-fast") return mpeg4::count_decode_traffic(bytes, out, file);
  if (codec == "bapindex") return bapindex::count_decode_traffic(bytes, file);
  return std::nullopt;
}

}  // namespace bap::bench
