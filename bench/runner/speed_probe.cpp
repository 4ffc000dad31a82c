#include "bench/runner/speed_probe.h"

#include <array>
#include <cstdint>

#include "reports/study.h"

namespace bap::bench {
namespace {

volatile std::uint64_t g_sink;

// Measured on a loaded 2-core VM over 4 runs × 3 clips × 6 decodes: dividing by a chain-only probe took
// the run-to-run spread of decode CPU time from 4.9 % to 3.2 % (rms), a search-only one to 3.3 %, both
// to 3.0 %; a 1 MiB memcpy made it worse (5.4 %), so memory bandwidth is left out.
void speed_probe_pass() {
  std::uint64_t a = 1, b = 2, c = 3, d = 4;
  for (int i = 0; i < 20000; ++i) {
    a = a * 6364136223846793005ULL + 1442695040888963407ULL, a ^= a >> 29;
    b = b * 6364136223846793005ULL + 1442695040888963407ULL, b ^= b >> 31;
    c = c * 2862933555777941757ULL + 3037000493ULL, c ^= c >> 27;
    d = d * 2862933555777941757ULL + 3037000493ULL, d ^= d >> 33;
  }
  static const std::array<std::uint32_t, 257> cum = [] {
    std::array<std::uint32_t, 257> t{};
    for (std::size_t i = 1; i < t.size(); ++i) t[i] = t[i - 1] + 1 + static_cast<std::uint32_t>((i * 2654435761u) >> 26);
    return t;
  }();
  std::uint32_t x = 12345, acc = 0;
  for (int i = 0; i < 2000; ++i) {
    x = x * 1664525u + 1013904223u;
    const std::uint32_t key = (x >> 8) % cum.back();
    std::size_t lo = 0, hi = 256;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (cum[mid] <= key) lo = mid;
      else hi = mid;
    }
    acc += static_cast<std::uint32_t>(lo);
  }
  g_sink = a ^ b ^ c ^ d ^ acc;
}

}  // namespace

Candidate speed_probe() { return {report::kSpeedProbe, speed_probe_pass, 1, 1, false}; }

}  // namespace bap::bench
