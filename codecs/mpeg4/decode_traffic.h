#pragma once
// The MPEG-4 decoders' counting variant: decodes like mpeg4::decode (bit-exact output) and counts,
// per symbol, the adaptive-model entries the search compares and the update touches. It runs the
// decoder's own loop (impl/decode_loop.h) with counting policies; the timed decoder's are empty.
#include <span>
#include <string>

#include "base/decode_traffic.h"
#include "codecs/motion/motion.h"

namespace bap::mpeg4 {

// out must be frames × dofs (see stream_info). Throws like decode().
DecodeTraffic count_decode_traffic(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file);

}  // namespace bap::mpeg4
