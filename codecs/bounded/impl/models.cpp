#include "codecs/bounded/impl/models.h"

#include <algorithm>
#include <cmath>

namespace bap::bounded::impl {
namespace {

Model build(int index) {
  // r1 = P(1)/P(0) from 0.002 to 0.95 (geometric means 0.002..20); s from r1 and the shape.
  constexpr double kAlpha[] = {1.0, 0.5, 0.7, 1.4};
  const int scale = index % kScales;
  const double alpha = kAlpha[index / kScales];
  const double mean = 0.002 * std::pow(1e4, scale / double(kScales - 1));
  const double r1 = mean / (1 + mean);
  const double s = std::pow(-std::log(r1), -1 / alpha);
  auto weight = [&](int z) { return std::exp(-std::pow(z / s, alpha)); };
  double total = 0;
  for (int z = 0; z < 1 << 16; ++z) {
    const double w = weight(z);
    total += w;
    if (w < 1e-18 * total) break;
  }
  Model m;
  // Symbols while their probability is worth a slot; the rest is the escape's mass.
  std::vector<double> p;
  double mass = 1;
  for (int z = 0; z < kMaxAlphabet; ++z) {
    const double pz = weight(z) / total;
    if (z >= 2 && pz * kProbScale < 0.5) break;
    p.push_back(pz);
    mass -= pz;
  }
  m.alphabet = static_cast<int>(p.size());
  p.push_back(std::max(mass, 0.0));
  std::vector<std::uint32_t> f(p.size());
  std::uint32_t sum = 0;
  for (std::size_t s = 0; s < p.size(); ++s) {
    f[s] = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(p[s] * kProbScale)));
    sum += f[s];
  }
  // Normalise on the most probable symbol (z = 0), which can afford it.
  const auto top = static_cast<std::size_t>(std::max_element(f.begin(), f.end()) - f.begin());
  f[top] = f[top] + kProbScale - sum;
  m.freq.resize(f.size());
  m.start.resize(f.size());
  m.cost.resize(f.size());
  std::uint32_t at = 0;
  for (std::size_t s = 0; s < f.size(); ++s) {
    m.freq[s] = static_cast<std::uint16_t>(f[s]);
    m.start[s] = static_cast<std::uint16_t>(at);
    m.cost[s] = std::log2(double(kProbScale) / f[s]);
    for (std::uint32_t k = 0; k < f[s]; ++k)
      m.table[at + k] = static_cast<std::uint32_t>(s) | (f[s] << 8) | (k << 20);
    at += f[s];
  }
  return m;
}

}  // namespace

const std::array<Model, kModels>& models() {
  static const std::array<Model, kModels> all = [] {
    std::array<Model, kModels> a;
    for (int i = 0; i < kModels; ++i) a[static_cast<std::size_t>(i)] = build(i);
    return a;
  }();
  return all;
}

}  // namespace bap::bounded::impl
