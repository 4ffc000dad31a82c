#include "energy/measurement.h"

namespace bap {

std::string Provenance::label() const {
  switch (kind) {
    case Kind::measured: return "measured:" + detail;
    case Kind::modeled: return "modeled:" + detail;
    case Kind::unavailable: break;
  }
  return "unavailable:" + detail;
}

std::string Provenance::code() const { return provenance_code(label()); }

std::string provenance_code(const std::string& label) {
  const auto colon = label.find(':');
  if (colon == std::string::npos) return label.substr(0, label.find_first_of(" (,;"));
  const std::string kind = label.substr(0, colon);
  std::string detail = label.substr(colon + 1);
  detail = detail.substr(0, detail.find_first_of(" (,;="));
  while (!detail.empty() && (detail.back() == ':' || detail.back() == '.')) detail.pop_back();
  return detail.empty() ? kind : kind + ":" + detail;
}

}  // namespace bap
