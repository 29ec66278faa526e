#include "engine/core/rng.h"

#include <cmath>

namespace unisat {
namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}


}  // namespace

void Rng::reseed(std::uint64_t seed) {
  seed_ = seed;
  std::uint64_t x = seed;
  for (auto& w : s_) w = splitmix64(x);
}

std::uint64_t Rng::below(std::uint64_t n) {
  // Lemire (2019), "Fast random integer generation in an interval".
  __uint128_t m = static_cast<__uint128_t>(next_u64()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<__uint128_t>(next_u64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

const Rng::ZigguratTables& Rng::ziggurat() {
  // Layer i >= 1 is the rectangle [0, x_i] x [f(x_i), f(x_{i+1})] of area V, f(x) =
  // exp(-x^2 / 2); the base strip [0, x_0] x [0, f(R)] of the same area holds the tail beyond
  // R = x_1 (Marsaglia and Tsang 2000; the strip and tail as in Doornik 2005).
  static const ZigguratTables z = [] {
    ZigguratTables t;
    auto fx = [](double v) { return std::exp(-0.5 * v * v); };
    t.x[0] = kZigguratV / fx(kZigguratR);
    t.x[1] = kZigguratR;
    for (int i = 2; i < 128; ++i) t.x[i] = std::sqrt(-2.0 * std::log(kZigguratV / t.x[i - 1] + fx(t.x[i - 1])));
    t.x[128] = 0.0;
    for (int i = 0; i < 129; ++i) t.f[i] = fx(t.x[i]);
    return t;
  }();
  return z;
}

double Rng::normal_slow(unsigned i, double U, double x) {
  const ZigguratTables& z = ziggurat();
  for (;;) {
    if (i == 0) {
      // The tail beyond R (Marsaglia 1964).
      double a, b;
      do {
        a = -std::log((static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53) / kZigguratR;
        b = -std::log((static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53);
      } while (b + b < a * a);
      return U > 0.0 ? kZigguratR + a : -(kZigguratR + a);
    }
    // The wedge: a uniform height in the layer, under the curve at x.
    if (z.f[i] + uniform() * (z.f[i + 1] - z.f[i]) < std::exp(-0.5 * x * x)) return x;
    // Rejected: a new draw.
    const std::uint64_t u = next_u64();
    i = static_cast<unsigned>(u & 127U);
    U = 2.0 * (static_cast<double>(u >> 11) * 0x1.0p-53) - 1.0;
    x = U * z.x[i];
    if (std::abs(x) < z.x[i + 1]) return x;
  }
}

Rng Rng::split(std::uint64_t stream) const {
  std::uint64_t x = seed_ ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  return Rng(splitmix64(x));
}

}  // namespace unisat
