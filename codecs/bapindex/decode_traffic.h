#pragma once
// BAP-Indexing's counting decoder: the bytes decode() reads and writes, walked segment by segment
// from the header exactly as decode() walks them (the decode loop's traffic is fixed by the shape).
#include <span>
#include <string>

#include "base/decode_traffic.h"

namespace bap::bapindex {

// Throws InputError like decode() on a bad stream.
DecodeTraffic count_decode_traffic(std::span<const std::byte> bytes, const std::string& file);

}  // namespace bap::bapindex
