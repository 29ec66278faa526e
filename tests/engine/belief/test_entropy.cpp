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
  lmb.components.push_back(LmbComponent::of(Label::prior(0, 1), 0.3, g1));
  lmb.components.push_back(LmbComponent::of(Label::birth(4, 0), 0.9, g2));
  lmb.components.push_back(LmbComponent::of(Label::prior(1, 1), 0.6, ParticleCloud::from_positions(pos)));
  auto H = [](double r, double hp) { return -r * std::log(r) - (1 - r) * std::log(1 - r) + r * hp; };
  const double c2 = std::pow(2 * std::numbers::pi * std::numbers::e, 2);
  // Histogram: ln(10 cells of 100 m^2).
  const double hist = H(0.3, 0.5 * std::log(c2 * 5000)) + H(0.9, 0.5 * std::log(c2 * 81)) +
                      H(0.6, std::log(10.0) + std::log(100.0));
  CHECK_THAT(lmb_entropy(lmb, EntropyParams{SmcEntropy::Histogram, 10.0}), WithinAbs(hist, 1e-12));
  // The paper's form: -w' ln(r w) = ln 10 - ln 0.6 for 10 equal weights.
  const double paper = H(0.3, 0.5 * std::log(c2 * 5000)) + H(0.9, 0.5 * std::log(c2 * 81)) +
                       H(0.6, std::log(10.0) - std::log(0.6));
  CHECK_THAT(lmb_entropy(lmb, EntropyParams{SmcEntropy::Weights, 10.0}), WithinAbs(paper, 1e-12));
}

TEST_CASE("the paper's SMC term is the entropy of the atoms r w_i", "[entropy]") {
  // r H = -sum_i (r w_i) ln(r w_i) for any weights.
  std::vector<Vec2> pos{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  ParticleCloud c = ParticleCloud::from_positions(pos);
  const std::vector<double> w{0.1, 0.2, 0.3, 0.4};
  for (std::size_t i = 0; i < 4; ++i) c.log_w[i] = std::log(w[i]);
  const double r = 0.35;
  double atoms = 0.0;
  for (double x : w) atoms -= r * x * std::log(r * x);
  const EntropyParams p{SmcEntropy::Weights, 10.0};
  const double H = smc_part_entropy(smc_part_figure(c, p), r, p);
  CHECK_THAT(r * H, WithinAbs(atoms, 1e-12));
  CHECK_THAT(weights_entropy(c), WithinAbs(-(0.1 * std::log(0.1) + 0.2 * std::log(0.2) + 0.3 * std::log(0.3) + 0.4 * std::log(0.4)), 1e-12));
}

namespace {

GaussianPart part(double w, double x, double y, double sxx, double syy, double sxy = 0.0) {
  GaussianPart p;
  p.weight = w;
  p.g.mean << x, y, 0, 0;
  p.g.cov = Vec4(sxx, syy, 1, 1).asDiagonal();
  p.g.cov(0, 1) = p.g.cov(1, 0) = sxy;
  return p;
}

/// -int p ln p over a fine grid: the reference for a 2-D Gaussian mixture.
double grid_entropy(const std::vector<GaussianPart>& parts, double x0, double x1, double y0, double y1, double step) {
  double h = 0.0;
  for (double x = x0; x < x1; x += step)
    for (double y = y0; y < y1; y += step) {
      double p = 0.0;
      for (const auto& q : parts) {
        const Mat2 S = q.g.pos_cov();
        const Vec2 e = Vec2(x + step / 2, y + step / 2) - q.g.pos_mean();
        p += q.weight * std::exp(-0.5 * e.dot(S.inverse() * e)) / (2 * std::numbers::pi * std::sqrt(S.determinant()));
      }
      if (p > 0) h -= p * std::log(p) * step * step;
    }
  return h;
}

}  // namespace

TEST_CASE("the mixture entropy estimator has the two-component closed forms", "[entropy][mixture]") {
  const Mat2 S = (Mat2() << 40, 10, 10, 25).finished();
  const double hg = gaussian_entropy(S);
  // One component: exactly the Gaussian entropy.
  CHECK_THAT(gaussian_mixture_entropy({part(1.0, 0, 0, 40, 25, 10)}), WithinAbs(hg, 1e-12));
  // Two coincident components: the same density, the same entropy.
  CHECK_THAT(gaussian_mixture_entropy({part(0.3, 5, 5, 40, 25, 10), part(0.7, 5, 5, 40, 25, 10)}), WithinAbs(hg, 1e-12));
  // Two components far apart (1 km, sigmas of a few metres): H = sum pi_k H_k + H(pi).
  for (double w : {0.5, 0.2, 0.9}) {
    const auto parts = std::vector<GaussianPart>{part(w, 0, 0, 40, 25, 10), part(1 - w, 1000, 0, 9, 16)};
    const double expect = w * hg + (1 - w) * gaussian_entropy(Vec2(9, 16).asDiagonal()) + bernoulli_entropy(w);
    CHECK_THAT(gaussian_mixture_entropy(parts), WithinAbs(expect, 1e-9));
  }
  // In between, against a numerical integration: two unit-weight Gaussians 2 sigma apart.
  const auto mid = std::vector<GaussianPart>{part(0.5, 0, 0, 25, 25), part(0.5, 10, 0, 25, 25)};
  const double ref = grid_entropy(mid, -40, 50, -40, 40, 0.25);
  CHECK_THAT(gaussian_mixture_entropy(mid), WithinAbs(ref, 0.1));
  // A Gaussian has the largest entropy for its covariance: the mixture's is at most that of its
  // moment-matched Gaussian.
  CHECK(gaussian_mixture_entropy(mid) <= gaussian_entropy(moment_match(mid).pos_cov()) + 1e-9);
}

TEST_CASE("a label with an SMC part and a GM part far apart has the grouping entropy", "[entropy][mixture]") {
  std::vector<Vec2> pos;
  for (int i = 0; i < 20; ++i) pos.emplace_back(10 * i + 5, 5);  // 20 cells
  LmbComponent c;
  c.label = Label::prior(0, 1);
  c.r = 0.8;
  c.smc_weight = 0.4;
  c.cloud = std::make_shared<const ParticleCloud>(ParticleCloud::from_positions(pos));
  c.gm.push_back(part(0.6, 900, 900, 16, 16));
  const double hg = gaussian_entropy(Vec2(16, 16).asDiagonal());
  const EntropyParams hist{SmcEntropy::Histogram, 10.0};
  CHECK_THAT(component_entropy(c, hist), WithinAbs(bernoulli_entropy(0.4) + 0.4 * std::log(2000.0) + 0.6 * hg, 1e-9));
  const EntropyParams paper{SmcEntropy::Weights, 10.0};
  CHECK_THAT(component_entropy(c, paper),
             WithinAbs(bernoulli_entropy(0.4) + 0.4 * (std::log(20.0) - std::log(0.8)) + 0.6 * hg, 1e-9));
  CHECK(c.mixed());
  CHECK(c.kind() == TrackKind::Gm);
}
