#pragma once
// The peer codecs a user would pick instead of bapindex or mpeg4, on Debian libraries
// (codecs/peers/FORMAT.md): magic numbers and the registry entries.
#include <cstdint>

#include "codecs/codec.h"

namespace bap::peers {

inline constexpr std::uint32_t kMagicQuantZstd = 0x31535a51u;  // "QZS1"
inline constexpr std::uint32_t kMagicQuantXz = 0x31585851u;    // "QXX1"
inline constexpr std::uint32_t kMagicQuantRans = 0x31415251u;  // "QRA1"
inline constexpr std::uint32_t kMagicZfp = 0x3150465au;        // "ZFP1"
inline constexpr std::uint32_t kMagicQuantBrotli = 0x31524251u;  // "QBR1"

CodecEntry quant_zstd_codec_entry();
CodecEntry quant_xz_codec_entry();
CodecEntry quant_rans_codec_entry();
CodecEntry zfp_codec_entry();
CodecEntry quant_brotli_codec_entry();

}  // namespace bap::peers
