// LMB differential entropy against closed forms.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "engine/belief/entropy.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

TEST_CASE("Bernoulli entropy has its closed form and limits", "[entropy]") {
  CHECK(bernoulli_entropy(0.0) == 0.0);
  CHECK(bernoulli_entropy(1.0) == 0.0);
  CHECK_THAT(bernoulli_entropy(0.5), WithinAbs(std::log(2.0), 1e-15));
  CHECK_THAT(bernoulli_entropy(0.2), WithinAbs(-0.2 * std::log(0.2) - 0.8 * std::log(0.8), 1e-15));
}

TEST_CASE("Gaussian entropy is 0.5 ln det(2 pi e Sigma)", "[entropy]") {
  Mat2 S;
  S << 25, 5, 5, 16;
  const double expect = 0.5 * std::log(std::pow(2 * std::numbers::pi * std::numbers::e, 2) * (25 * 16 - 25));
  CHECK_THAT(gaussian_entropy(S), WithinAbs(expect, 1e-12));
}

TEST_CASE("the histogram estimator is exact for a uniform cloud on whole cells", "[entropy]") {
  // 400 particles, one at the centre of each cell of a 20 x 20 block of 10 m cells:
  // a uniform density over 40000 m^2 has entropy ln(40000).
  ParticleCloud c;
  std::vector<Vec2> pos;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) pos.emplace_back(5 + 10 * i, 5 + 10 * j);
  c = ParticleCloud::from_positions(pos);
  CHECK_THAT(cloud_entropy(c, 10.0), WithinAbs(std::log(40000.0), 1e-12));
  // With one particle per cell it is the paper's -w' ln w plus ln(cell area).
  CHECK_THAT(cloud_entropy(c, 10.0), WithinAbs(std::log(400.0) + std::log(100.0), 1e-12));
  // Reweighting: half the mass on 200 cells, half on the other 200 gives the same value;
  // all mass on 100 cells gives ln(100 * 100).
  for (std::size_t i = 0; i < c.size(); ++i) c.log_w[i] = i < 100 ? 0.0 : -1e300;
  c.normalise();
  CHECK_THAT(cloud_entropy(c, 10.0), WithinAbs(std::log(10000.0), 1e-9));
}

TEST_CASE("the histogram estimator approaches the Gaussian entropy for a large sample", "[entropy]") {
  Rng rng(5);
  std::vector<Vec2> pos;
  const double s = 40.0;
  for (int i = 0; i < 200000; ++i) pos.emplace_back(s * rng.normal(), s * rng.normal());
  const ParticleCloud c = ParticleCloud::from_positions(pos);
  CHECK_THAT(cloud_entropy(c, 5.0), WithinAbs(gaussian_entropy(Mat2::Identity() * s * s), 0.02));
}

TEST_CASE("LMB entropy of known components equals the closed form", "[entropy]") {
  Lmb lmb;
  Gaussian g1;
  g1.cov = Vec4(100, 50, 1, 1).asDiagonal();
  Gaussian g2;
  g2.cov = Vec4(9, 9, 0, 0).asDiagonal();
  std::vector<Vec2> pos;
  for (int i = 0; i < 10; ++i) pos.emplace_back(10 * i + 1, 3);  // 10 distinct 10 m cells
  lmb.components.push_back({Label::prior(0, 1), 0.3, g1});
  lmb.components.push_back({Label::birth(4, 0), 0.9, g2});
  lmb.components.push_back({Label::prior(1, 1), 0.6, ParticleCloud::from_positions(pos)});
  auto H = [](double r, double hp) { return -r * std::log(r) - (1 - r) * std::log(1 - r) + r * hp; };
  const double c2 = std::pow(2 * std::numbers::pi * std::numbers::e, 2);
  const double expect = H(0.3, 0.5 * std::log(c2 * 5000)) + H(0.9, 0.5 * std::log(c2 * 81)) +
                        H(0.6, std::log(10.0) + std::log(100.0));
  CHECK_THAT(lmb_entropy(lmb, 10.0), WithinAbs(expect, 1e-12));
}
