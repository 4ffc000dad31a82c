#include "codecs/bounded/impl/rans.h"

#include <cstring>

namespace bap::bounded::impl {

void RansEncoder::finish(std::vector<std::byte>& out) const {
  const std::size_t at = out.size();
  out.resize(at + kStateBytes + 2 * words_.size());
  std::memcpy(out.data() + at, state_.data(), kStateBytes);
  std::byte* w = out.data() + at + kStateBytes;
  for (std::size_t i = words_.size(); i-- > 0; w += 2) std::memcpy(w, &words_[i], 2);
}

}  // namespace bap::bounded::impl
