// GLMB to LMB conversion and the estimator.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "engine/belief/estimator.h"
#include "engine/belief/factored_glmb.h"
#include "engine/belief/lmb.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

namespace {

Track gm(Label l, double x, double y, double var) {
  Gaussian g;
  g.mean << x, y, 0, 0;
  g.cov = Vec4(var, var, 0, 0).asDiagonal();
  return Track{l, std::make_shared<TrackDensity>(g)};
}

}  // namespace

TEST_CASE("LMB existence is the summed weight of the hypotheses holding the label", "[lmb]") {
  Glmb g;
  const Label a = Label::prior(0, 1), b = Label::birth(3, 0);
  g.tracks = {gm(a, 0, 0, 4), gm(a, 10, 0, 4), gm(b, 50, 50, 9)};
  g.hyps = {{{0}, std::log(0.3)}, {{1, 2}, std::log(0.5)}, {{}, std::log(0.2)}};
  const Lmb lmb = to_lmb(g);
  REQUIRE(lmb.components.size() == 2);
  CHECK(lmb.components[0].label == a);
  CHECK_THAT(lmb.components[0].r, WithinAbs(0.8, 1e-12));
  CHECK_THAT(lmb.components[1].r, WithinAbs(0.5, 1e-12));
  // Moment matching of a's two histories: mean 0.3/0.8 * 0 + 0.5/0.8 * 10, and the spread
  // of the means adds to the covariance.
  const Gaussian m = lmb.components[0].moments();
  const double w1 = 0.3 / 0.8, w2 = 0.5 / 0.8;
  CHECK_THAT(m.mean(0), WithinAbs(w2 * 10, 1e-12));
  CHECK_THAT(m.cov(0, 0), WithinAbs(4 + w1 * w2 * 100, 1e-12));
  CHECK_THAT(m.cov(1, 1), WithinAbs(4, 1e-12));
  CHECK(lmb.components[0].kind() == TrackKind::Gm);
}

TEST_CASE("the estimate is the best hypothesis of the MAP cardinality", "[estimator]") {
  Glmb g;
  const Label a = Label::prior(0, 1), b = Label::prior(0, 2), c = Label::birth(1, 0);
  g.tracks = {gm(a, 0, 0, 4), gm(b, 10, 0, 4), gm(c, 50, 50, 9)};
  // Cardinality: n=1 has 0.25 + 0.2 = 0.45, n=2 has 0.35 + 0.2 = 0.55 -> MAP n* = 2, and the
  // best 2-hypothesis is {a, c} even though {a} alone weighs more than {a, b}.
  g.hyps = {{{0}, std::log(0.25)}, {{2}, std::log(0.2)}, {{0, 1}, std::log(0.2)}, {{0, 2}, std::log(0.35)}};
  const Lmb lmb = to_lmb(g);
  const auto est = estimate(g, lmb);
  CHECK(map_cardinality(g.cardinality()) == 2);
  REQUIRE(est.size() == 2);
  CHECK(est[0].label == a);
  CHECK(est[1].label == c);
  CHECK_THAT(est[0].r, WithinAbs(0.8, 1e-12));
  CHECK_THAT(est[1].moments.mean(0), WithinAbs(50, 1e-12));
}

namespace {

Track smc(Label l, double x, double y, int n) {
  std::vector<Vec2> pos;
  for (int i = 0; i < n; ++i) pos.emplace_back(x + i, y);
  return Track{l, std::make_shared<TrackDensity>(ParticleCloud::from_positions(pos))};
}

}  // namespace

TEST_CASE("a label with SMC and GM histories keeps both parts of its mixture", "[lmb][mixture]") {
  // c2:3 missed in one hypothesis (its cloud far west) and detected in another (a GM track):
  // p_l is the mixture 0.5/0.8 cloud + 0.3/0.8 Gaussian, never one wide Gaussian between them.
  Glmb g;
  const Label a = Label::prior(2, 3);
  g.tracks = {smc(a, 100, 500, 10), gm(a, 600, 600, 4)};
  g.hyps = {{{0}, std::log(0.5)}, {{1}, std::log(0.3)}, {{}, std::log(0.2)}};
  const Lmb lmb = to_lmb(g);
  REQUIRE(lmb.components.size() == 1);
  const LmbComponent& c = lmb.components[0];
  CHECK_THAT(c.r, WithinAbs(0.8, 1e-12));
  CHECK_THAT(c.smc_weight, WithinAbs(0.625, 1e-12));
  REQUIRE(c.gm.size() == 1);
  CHECK_THAT(c.gm[0].weight, WithinAbs(0.375, 1e-12));
  CHECK(c.gm[0].g.mean(0) == 600.0);
  CHECK(c.cloud->size() == 10);
  CHECK(c.mixed());
  CHECK(c.kind() == TrackKind::Smc);
  // The moments of the whole mixture: its mean lies between the parts.
  CHECK_THAT(c.moments().mean(0), WithinAbs(0.625 * 104.5 + 0.375 * 600, 1e-9));
  CHECK_THAT(c.gm_moments().mean(0), WithinAbs(600, 1e-12));
}

TEST_CASE("a label with many GM histories keeps the heaviest and merges the rest into the nearest", "[lmb][mixture]") {
  Glmb g;
  const Label a = Label::birth(1, 0);
  const int n = static_cast<int>(kMaxGaussianParts) + 4;
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    g.tracks.push_back(gm(a, 100.0 * i, 0, 4));
    const double w = 1.0 / (i + 1);
    total += w;
    g.hyps.push_back({{i}, std::log(w)});
  }
  g.normalise();
  const Lmb lmb = to_lmb(g);
  REQUIRE(lmb.components.size() == 1);
  const auto& parts = lmb.components[0].gm;
  REQUIRE(parts.size() == kMaxGaussianParts);
  double wsum = 0.0;
  for (const auto& p : parts) wsum += p.weight;
  CHECK_THAT(wsum, WithinAbs(1.0, 1e-12));
  // The lightest kept part (at x = 1500) took the four lighter ones (x = 1600..1900), and the
  // parts are sorted again by weight.
  for (std::size_t i = 1; i < parts.size(); ++i) CHECK(parts[i - 1].weight >= parts[i].weight);
  const auto merged = std::find_if(parts.begin(), parts.end(), [](const GaussianPart& p) { return p.g.mean(0) > 1500; });
  REQUIRE(merged != parts.end());
  const auto& last = *merged;
  double w_tail = 0.0, x_tail = 0.0;
  for (int i = 15; i < n; ++i) {
    w_tail += 1.0 / (i + 1) / total;
    x_tail += 100.0 * i / (i + 1) / total;
  }
  CHECK_THAT(last.weight, WithinAbs(w_tail, 1e-12));
  CHECK_THAT(last.g.mean(0), WithinAbs(x_tail / w_tail, 1e-9));
}

TEST_CASE("the LMB and the estimate of a factored belief are those of the product", "[lmb][estimator]") {
  // Three factors; the product's estimate (formed explicitly) and the one found by dynamic
  // programming over the factors agree, for many random weightings.
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    FactoredGlmb fg;
    for (int f = 0; f < 3; ++f) {
      Glmb g;
      const Label l1 = Label::prior(f, 1), l2 = Label::prior(f, 2);
      g.tracks = {gm(l1, 100.0 * f, 0, 4), gm(l2, 100.0 * f, 50, 4), gm(l1, 100.0 * f + 10, 0, 9)};
      g.hyps = {{{}, std::log(rng.uniform() + 1e-3)},
                {{0}, std::log(rng.uniform() + 1e-3)},
                {{2}, std::log(rng.uniform() + 1e-3)},
                {{0, 1}, std::log(rng.uniform() + 1e-3)}};
      g.normalise();
      fg.factors.push_back(std::move(g));
    }
    const Glmb joint = joint_glmb(fg, 1000);
    REQUIRE(joint.hyps.size() == 64);
    const auto pf = fg.cardinality(), pj = joint.cardinality();
    REQUIRE(pf.size() == pj.size());
    for (std::size_t n = 0; n < pf.size(); ++n) CHECK_THAT(pf[n], WithinAbs(pj[n], 1e-12));
    const Lmb lf = to_lmb(fg), lj = to_lmb(joint);
    REQUIRE(lf.components.size() == lj.components.size());
    for (std::size_t i = 0; i < lf.components.size(); ++i) {
      CHECK(lf.components[i].label == lj.components[i].label);
      CHECK_THAT(lf.components[i].r, WithinAbs(lj.components[i].r, 1e-12));
      CHECK_THAT(lf.components[i].moments().mean(0), WithinAbs(lj.components[i].moments().mean(0), 1e-9));
    }
    const auto ef = estimate(fg, lf), ej = estimate(joint, lj);
    REQUIRE(ef.size() == ej.size());
    for (std::size_t i = 0; i < ef.size(); ++i) {
      CHECK(ef[i].label == ej[i].label);
      CHECK(ef[i].moments.mean == ej[i].moments.mean);
    }
  }
}

TEST_CASE("labels print and parse", "[label]") {
  CHECK(Label::prior(2, 3).str() == "c2:3");
  CHECK(Label::birth(120, 0).str() == "b120:0");
  CHECK(parse_label("b120:0") == Label::birth(120, 0));
  CHECK(!parse_label("x1:2"));
  CHECK(!parse_label("c1:"));
  CHECK(!parse_label("c1:2x"));
}
