// Seeded pseudo-random generator used for every random draw of the engine.
//
// xoshiro256** (Blackman and Vigna 2018) seeded through splitmix64, with our own uniform and
// normal transforms so that a seed gives the same stream on every standard library (the
// distributions of <random> are implementation-defined). Same seed, same run, bit for bit.
#pragma once

#include <array>
#include <cstdint>

namespace unisat {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed);
  std::uint64_t seed() const { return seed_; }

  /// Next raw 64-bit value.
  std::uint64_t next_u64();
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer on [0, n), n > 0 (Lemire's multiply-shift, rejection for exactness).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal draw (Marsaglia polar method, the spare value is cached).
  double normal();
  /// An independent generator derived from this one's seed and a stream index; used to give
  /// parallel tasks their own streams without depending on scheduling order.
  Rng split(std::uint64_t stream) const;

 private:
  std::uint64_t seed_ = 0;
  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace unisat
