// GLMB to LMB conversion and the estimator.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/belief/estimator.h"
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

TEST_CASE("labels print and parse", "[label]") {
  CHECK(Label::prior(2, 3).str() == "c2:3");
  CHECK(Label::birth(120, 0).str() == "b120:0");
  CHECK(parse_label("b120:0") == Label::birth(120, 0));
  CHECK(!parse_label("x1:2"));
  CHECK(!parse_label("c1:"));
  CHECK(!parse_label("c1:2x"));
}
