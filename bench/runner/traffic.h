#pragma once
// The counting decoders by codec name: what one decode reads and writes (the bus model's input).
#include <optional>
#include <span>
#include <string>

#include "codecs/common/decode_traffic.h"
#include "codecs/motion/motion.h"

namespace bap::bench {

// Empty when the codec has no counting decoder. `out` is scratch of the decoded shape.
std::optional<DecodeTraffic> count_decode_traffic(const std::string& codec, std::span<const std::byte> bytes,
                                                  MotionMatrix& out, const std::string& file);

}  // namespace bap::bench
