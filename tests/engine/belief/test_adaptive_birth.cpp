// Adaptive birth (engine/belief/adaptive_birth.h): the existence rule in closed form, and why
// false tracks lived under clutter (issue 31): each false detection was a birth of existence
// r_b, so one more false detection falling near it made it a track of the estimate.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "engine/belief/adaptive_birth.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "tests/bench/demo_scene.h"
#include "tests/support/filter_support.h"
#include "tests/support/test_support.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using test::empty_filter;
using test::existence;

namespace {

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

BirthParams rule(BirthRule r, double r_b, double lambda_b) {
  BirthParams p;
  p.rule = r;
  p.r_b = r_b;
  p.lambda_b = lambda_b;
  return p;
}

/// The model of the GM-GLMB demo scene of Vo and Vo's toolbox (tests/bench/demo_scene.h): a
/// 2 km square seen whole, 30 false detections a scan over it, sigma 10 m, P_D 0.98, P_S 0.99,
/// near-constant velocity, r_b 0.03, lambda_b 0.2, no prior objects.
Mission cluttered_square(BirthRule r) {
  Mission m = bench::demo_mission();
  m.birth.rule = r;
  return m;
}

/// 30 false detections on a grid 300 m apart, shifted by `shift`.
std::vector<Vec2> grid(Vec2 shift) {
  std::vector<Vec2> z;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j) z.push_back(Vec2(150.0 + 300.0 * i, 250.0 + 300.0 * j) + shift);
  return z;
}

}  // namespace

TEST_CASE("per measurement, each unexplained measurement gets r_b (1 - r_U)", "[birth]") {
  const auto r = birth_existence(rule(BirthRule::PerMeasurement, 0.05, 0.1), {1.0, 0.5, 0.0, 1.0});
  REQUIRE(r.size() == 4);
  CHECK(r[0] == 0.05);
  CHECK(r[1] == 0.025);
  CHECK(r[2] == 0.0);
  CHECK(r[3] == 0.05);
}

TEST_CASE(
    "spread, a scan expects lambda_b births over its unexplained measurements, each at most r_b (1 "
    "- r_U)",
    "[birth]") {
  const BirthParams p = rule(BirthRule::Spread, 0.05, 0.1);
  // 30 unexplained measurements and one explained: lambda_b / 30 each, 0 for the explained one.
  std::vector<double> u(30, 1.0);
  u.push_back(0.0);
  const auto r = birth_existence(p, u);
  CHECK_THAT(sum(r), WithinRel(0.1, 1e-12));
  CHECK_THAT(r[0], WithinRel(0.1 / 30.0, 1e-12));
  CHECK(r[30] == 0.0);
  // In proportion to 1 - r_U: a half-explained measurement gets half of a whole one.
  const auto half = birth_existence(p, std::vector<double>{1.0, 0.5, 1.0, 1.0, 1.0});
  CHECK_THAT(half[1], WithinRel(0.5 * half[0], 1e-12));
  CHECK_THAT(sum(half), WithinRel(0.1, 1e-12));
  // Few unexplained measurements: lambda_b / sum > r_b, so each gets r_b (1 - r_U), as per
  // measurement (a lone detection is a birth of r_b, a well explained one stays negligible).
  CHECK(birth_existence(p, {1.0}) == std::vector<double>{0.05});
  CHECK(birth_existence(p, {1.0, 0.2}) ==
        birth_existence(rule(BirthRule::PerMeasurement, 0.05, 0.1), {1.0, 0.2}));
  CHECK(birth_existence(p, {1e-4})[0] == 0.05 * 1e-4);
  // Nothing unexplained, nothing born; lambda_b = 0, no birth.
  CHECK(birth_existence(p, {0.0, 0.0}) == std::vector<double>{0.0, 0.0});
  CHECK(birth_existence(p, {}).empty());
  CHECK(birth_existence(rule(BirthRule::Spread, 0.05, 0.0), {1.0, 1.0}) ==
        std::vector<double>{0.0, 0.0});
}

TEST_CASE(
    "the filter's births of a scan expect lambda_b objects however many false detections it holds",
    "[birth]") {
  for (const BirthRule r : {BirthRule::Spread, BirthRule::PerMeasurement}) {
    GlmbFilter f = empty_filter(cluttered_square(r));
    REQUIRE(f.step(test::scan_at(0, Vec2(1000, 1000), grid(Vec2(0, 0)))) == std::nullopt);
    REQUIRE(f.pending_births().size() == 30);
    double expected = 0.0;
    for (const auto& b : f.pending_births()) expected += std::exp(b.log_r);
    INFO((r == BirthRule::Spread ? "spread" : "per measurement"));
    // Spread: lambda_b = 0.2. Per measurement: 30 r_b = 0.9 births a scan, where the demo's
    // truth has 12 births in 100 scans.
    CHECK_THAT(expected, WithinRel(r == BirthRule::Spread ? 0.2 : 0.9, 1e-9));
  }
}

TEST_CASE(
    "a false detection near a false detection of the last scan makes a track under per-measurement "
    "birth only",
    "[birth]") {
  // Scan 0: 30 false detections and an object at (1850, 1800) moving at -10 m/s in x. Scan 1:
  // 30 false detections of which one falls 5 m from a false detection of scan 0 (inside the
  // gate of its birth, where L = P_D g / kappa is about 64), the others 212 m from any (outside
  // every gate), and the object. Scan 2: the object alone.
  const Vec2 object0(1850, 1800), v(-10, 0);
  std::vector<Vec2> z0 = grid(Vec2(0, 0));
  z0.push_back(object0);
  std::vector<Vec2> z1 = grid(Vec2(150, 150));
  z1.front() = z0.front() + Vec2(3, 4);
  z1.push_back(object0 + v);
  const std::vector<Vec2> z2{object0 + 2.0 * v};
  const Label clutter_birth = Label::birth(0, 0), object_birth = Label::birth(0, 30);

  for (const BirthRule r : {BirthRule::PerMeasurement, BirthRule::Spread}) {
    INFO((r == BirthRule::Spread ? "spread" : "per measurement"));
    GlmbFilter f = empty_filter(cluttered_square(r));
    REQUIRE(f.step(test::scan_at(0, Vec2(1000, 1000), z0)) == std::nullopt);
    REQUIRE(f.step(test::scan_at(1, Vec2(1000, 1000), z1)) == std::nullopt);
    Lmb lmb = to_lmb(f.belief());
    const auto est1 = estimate(f.belief(), lmb);
    const double r_clutter = existence(lmb, clutter_birth);
    const bool reported = std::any_of(est1.begin(), est1.end(),
                                      [&](const Estimate& e) { return e.label == clutter_birth; });
    if (r == BirthRule::PerMeasurement) {
      // The cause: r_B = 0.03, and one false detection in its gate lifts it to
      // 0.03 L / (0.97 + 0.03 L) = 0.66, as likely an object as the real one (0.64, its
      // second detection 10 m from its first): the MAP cardinality is 1 of the two, and the
      // estimate shows the false one.
      CHECK(r_clutter > 0.6);
      CHECK(existence(lmb, object_birth) > 0.6);
      CHECK(reported);
      CHECK(est1.size() == 1);
    } else {
      // r_B = 0.2 / 31: the same pair stays at 0.0065 L / (1 + 0.0065 L) = 0.30, and the
      // object's at 0.29.
      CHECK(r_clutter < 0.35);
      CHECK(existence(lmb, object_birth) < 0.35);
      CHECK(est1.empty());
    }
    // An object is one more detection away under the spread rule, and a track under both.
    REQUIRE(f.step(test::scan_at(2, Vec2(1000, 1000), z2)) == std::nullopt);
    lmb = to_lmb(f.belief());
    const auto est2 = estimate(f.belief(), lmb);
    CHECK(existence(lmb, object_birth) > 0.8);
    REQUIRE(est2.size() == 1);
    CHECK(est2.front().label == object_birth);
    CHECK((est2.front().moments.pos_mean() - (object0 + 2.0 * v)).norm() < 10.0);
  }
}

TEST_CASE(
    "under the demo scene's clutter an object is a track at its third detection, not its second, "
    "wherever its second falls",
    "[birth]") {
  // The count error the spread rule leaves on the demo scene (bench_demo_scene: 0.24 of its
  // 0.32 at the 11 scans of a birth or a death) is this lag, and it is the model's answer, not
  // a defect: with 31 unexplained detections a candidate has r_B = 0.2 / 31, and a second
  // detection at the very centre of its gate has the largest likelihood ratio there is, L_max =
  // P_D / (kappa 2 pi sigma_S^2), sigma_S^2 = the birth's 10 m and 10 m/s, the motion's 8.3 m^2
  // and the sensor's 10 m (308 m^2), so 67.4. r_B L_max / (1 - r_B + r_B L_max) = 0.30: no
  // object first seen among 30 false detections is a track at its second detection, 2 of
  // every object's scans are missed, 12 births in 100 scans cost 0.24.
  const Mission m = cluttered_square(BirthRule::Spread);
  const Vec2 object(1000, 1000);  // seen at the same place twice: the centre of its gate
  std::vector<Vec2> z0 = grid(Vec2(0, 0));
  z0.push_back(object);
  const Label object_birth = Label::birth(0, 30);
  GlmbFilter f = empty_filter(m);
  REQUIRE(f.step(test::scan_at(0, Vec2(1000, 1000), z0)) == std::nullopt);
  const double r_b = 0.2 / 31.0;
  const double kappa = m.sensor.clutter_rate / (std::acos(-1.0) * m.sensor.r_out * m.sensor.r_out);
  const double s2 = 10.0 * 10.0 + 10.0 * 10.0 + 5.0 * 5.0 / 3.0 + 10.0 * 10.0;
  const double l_max = m.sensor.p_d / (kappa * 2.0 * std::acos(-1.0) * s2);
  CHECK_THAT(l_max, WithinRel(67.4, 0.01));
  const double r_max = r_b * l_max / (1.0 - r_b + r_b * l_max);
  REQUIRE(f.step(test::scan_at(1, Vec2(1000, 1000), {object})) == std::nullopt);
  Lmb lmb = to_lmb(f.belief());
  CHECK_THAT(existence(lmb, object_birth), WithinAbs(r_max, 0.001));
  CHECK(existence(lmb, object_birth) < 0.5);
  CHECK(estimate(f.belief(), lmb).empty());
  // The third detection makes it a track.
  REQUIRE(f.step(test::scan_at(2, Vec2(1000, 1000), {object})) == std::nullopt);
  lmb = to_lmb(f.belief());
  CHECK(existence(lmb, object_birth) > 0.9);
  CHECK(estimate(f.belief(), lmb).size() == 1);
}

TEST_CASE("a team's births are spread over the measurements of all its scans", "[birth]") {
  Mission m = cluttered_square(BirthRule::Spread);
  m.agents.push_back(m.agents[0]);
  m.agents[0].name = "a";
  m.agents[1].name = "b";
  REQUIRE(!m.validate());
  GlmbFilter f = empty_filter(m);
  const std::vector<Vec2> all = grid(Vec2(0, 0));
  const std::vector<Vec2> first(all.begin(), all.begin() + 10), second(all.begin() + 10, all.end());
  REQUIRE(f.step(TeamScan{0,
                          {test::agent_scan(0, 0, Vec2(1000, 1000), first),
                           test::agent_scan(1, 0, Vec2(1000, 1000), second)}}) == std::nullopt);
  REQUIRE(f.pending_births().size() == 30);
  double expected = 0.0;
  for (const auto& b : f.pending_births()) expected += std::exp(b.log_r);
  CHECK_THAT(expected, WithinRel(0.2, 1e-9));
}
