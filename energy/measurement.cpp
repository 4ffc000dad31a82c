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

}  // namespace bap
