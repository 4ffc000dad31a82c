// PLACEHOLDER until the MPEG-4-style codec lands (issue 4); replaced by the real registration.
#include "codecs/codec.h"
#include "codecs/common/error.h"
namespace bap {
CodecEntry mpeg4_codec_entry() {
  return {"mpeg4", "MPEG-4-style (not built yet)", ".m4b", 0x3134504du,
          [](const CodecOptions&) -> std::unique_ptr<Codec> { throw UsageError("mpeg4 is not built yet"); }};
}
CodecEntry mpeg4_fast_codec_entry() {
  return {"mpeg4-fast", "MPEG-4-style, modern coder (not built yet)", ".m4f", 0x3134464du,
          [](const CodecOptions&) -> std::unique_ptr<Codec> { throw UsageError("mpeg4-fast is not built yet"); }};
}
}  // namespace bap
