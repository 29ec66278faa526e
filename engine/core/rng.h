// Seeded pseudo-random generator used for every random draw of the engine.
//
// xoshiro256** (Blackman and Vigna 2018) seeded through splitmix64, with our own uniform and
// normal transforms so that a seed gives the same stream on every standard library (the
// distributions of <random> are implementation-defined). Same seed, same run, bit for bit.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace unisat {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed);
  std::uint64_t seed() const { return seed_; }

  /// Next raw 64-bit value.
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer on [0, n), n > 0 (Lemire's multiply-shift, rejection for exactness).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal draw (ziggurat of 128 layers: one 64-bit draw for 98.8% of the draws).
  double normal() {
    const ZigguratTables& z = ziggurat();
    const std::uint64_t u = next_u64();
    const auto i = static_cast<unsigned>(u & 127U);                         // the layer: bits 0..6
    const double U = 2.0 * (static_cast<double>(u >> 11) * 0x1.0p-53) - 1.0;  // bits 11..63, in [-1, 1)
    const double x = U * z.x[i];
    if (std::abs(x) < z.x[i + 1]) return x;  // inside the part of the layer under the curve
    return normal_slow(i, U, x);
  }
  /// An independent generator derived from this one's seed and a stream index; used to give
  /// parallel tasks their own streams without depending on scheduling order.
  Rng split(std::uint64_t stream) const;

 private:
  static constexpr double kZigguratR = 3.442619855899;
  static constexpr double kZigguratV = 9.91256303526217e-3;
  struct ZigguratTables {
    double x[129];
    double f[129];
  };
  static const ZigguratTables& ziggurat();
  double normal_slow(unsigned i, double U, double x);  // the base strip's tail and the wedges
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t seed_ = 0;
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace unisat
