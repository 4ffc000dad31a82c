#pragma once
// `--codecs` lists with settings, as lzbench's `-e zstd,1,3,19`: `quant-zstd:level=1,3,19`,
// `bounded-pack:max-error=0.1,1:block=8,16`, `mpeg4,zfp`. Every name and value is checked against
// the registry's option specs before any work.
#include <string>
#include <utility>
#include <vector>

#include "codecs/codec.h"

namespace bap::bench {

struct CodecChoice {
  std::string name;      // a registered codec, or one of the caller's extra names (tables' stream labels)
  const CodecEntry* entry = nullptr;  // null for an extra name
  std::vector<std::pair<std::string, std::vector<std::string>>> settings;  // option → values, as given
  // The frontier grid: the codec's sweep with each given option's values in place of that dimension
  // (or added as a dimension of its own when the sweep has none), in the order given.
  std::vector<CodecOptions> grid(bool reduced) const;
  std::string text() const;  // "quant-zstd:level=1,3,19"
};

// Splits on ',': a part whose name (before any ':') is a codec starts an entry, `OPTION=V` after a ':'
// starts a setting, and a bare part is one more value of the setting before it. UsageError naming the
// option (`flag`), the value and what is allowed, for an unknown name, option or value.
std::vector<CodecChoice> parse_codec_list(const std::string& text, const std::string& flag,
                                          const std::vector<std::string>& extra_names = {});

}  // namespace bap::bench
