// PLACEHOLDER until the BAP-Indexing codec lands (issue 3); replaced by the real registration.
#include "codecs/codec.h"
#include "codecs/common/error.h"
namespace bap {
CodecEntry bapindex_codec_entry() {
  return {"bapindex", "BAP-Indexing (not built yet)", ".bai", 0x31494142u,
          [](const CodecOptions&) -> std::unique_ptr<Codec> { throw UsageError("bapindex is not built yet"); }};
}
}  // namespace bap
