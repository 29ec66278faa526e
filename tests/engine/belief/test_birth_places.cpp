// Birth places (engine/belief/birth_places.h): a place given in the mission, or learnt from
// where an adaptive birth became a track, is a birth in the prediction itself, so an object
// that enters there is a track at its first detection (issue 31: the toolbox's filter is told
// its scene's four birth places, and counts 0.15; told nothing, ours must see an object three
// times among 30 false detections).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "engine/belief/birth_places.h"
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

const double kPi = std::acos(-1.0);

double kappa(const Mission& m) { return m.sensor.clutter_rate / (kPi * m.sensor.r_out * m.sensor.r_out); }

/// The likelihood ratio P_D g(z) / kappa of a detection `d` metres from a birth at a place,
/// predicted one step: position variance the birth's 10 m and 10 m/s, the motion's 5^2 / 3
/// and the sensor's 10 m (308 m^2 a coordinate).
double ratio(const Mission& m, double d) {
  const double s2 = 10.0 * 10.0 + 10.0 * 10.0 + 5.0 * 5.0 / 3.0 + 10.0 * 10.0;
  return m.sensor.p_d * std::exp(-0.5 * d * d / s2) / (2.0 * kPi * s2) / kappa(m);
}

/// A birth of existence r, then one detection with ratio L: its existence after the update,
/// counting the hypothesis where it is born and missed (the detection then clutter).
double after_detection(double r, double L, double p_d) {
  return r * (L + 1.0 - p_d) / (1.0 - r * p_d + r * L);
}

}  // namespace

TEST_CASE("a start joins the nearest place within the merge distance, else it is a new place", "[birth]") {
  std::vector<BirthPlace> places;
  CHECK(learn_birth_place(places, Vec2(100, 100), 50.0, 10) == 0);
  CHECK(learn_birth_place(places, Vec2(500, 100), 50.0, 10) == 1);
  // 30 m from the first: it joins it, and the place moves to the mean of its two starts.
  CHECK(learn_birth_place(places, Vec2(130, 100), 50.0, 10) == 0);
  REQUIRE(places.size() == 2);
  CHECK(places[0].starts == 2);
  CHECK(places[0].at_m.isApprox(Vec2(115, 100)));
  // Nearer the second of two in reach.
  places.push_back(BirthPlace{Vec2(160, 100), 1});
  CHECK(learn_birth_place(places, Vec2(150, 100), 50.0, 10) == 2);
  // 51 m from every place: new; none once there are max_places.
  CHECK(learn_birth_place(places, Vec2(300, 300), 50.0, 4) == 3);
  CHECK(learn_birth_place(places, Vec2(900, 900), 50.0, 4) == -1);
  CHECK(places.size() == 4);
  // A given place counts its starts and stays where it was given.
  std::vector<BirthPlace> given{BirthPlace{Vec2(0, 0), 0, true}};
  CHECK(learn_birth_place(given, Vec2(10, 0), 50.0, 10) == 0);
  CHECK(given[0].starts == 1);
  CHECK(given[0].at_m == Vec2(0, 0));
}

TEST_CASE("a learnt place's existence is the rate of its starts over the scans it was seen, at most r_b", "[birth]") {
  BirthPlace p{Vec2(0, 0), 1};
  CHECK(p.existence(0.03) == 0.03);  // not seen yet
  p.scans_seen = 10;
  CHECK(p.existence(0.03) == 0.03);  // 1 / 10 > r_b
  p.scans_seen = 50;
  CHECK(p.existence(0.03) == 1.0 / 50.0);
  p.starts = 3;
  p.scans_seen = 200;
  CHECK(p.existence(0.03) == 3.0 / 200.0);
  // A given place: r_b always.
  CHECK(BirthPlace{Vec2(0, 0), 0, true, 1000}.existence(0.03) == 0.03);
  // Forgotten below r_b / 10: one start in 333 scans is 0.003003, in 334 0.002994.
  CHECK(!BirthPlace{Vec2(0, 0), 1, false, 333}.forgotten(0.03));
  CHECK(BirthPlace{Vec2(0, 0), 1, false, 334}.forgotten(0.03));
  CHECK(!BirthPlace{Vec2(0, 0), 2, false, 334}.forgotten(0.03));
  CHECK(!BirthPlace{Vec2(0, 0), 0, true, 100000}.forgotten(0.03));
}

TEST_CASE("a learnt place no object enters again is forgotten after 10 / r_b scans", "[birth]") {
  Mission m = bench::demo_mission();
  m.birth.learn_places = true;
  GlmbFilter f = empty_filter(m);
  // One object, learnt at t = 2 (as below), then seen standing still far from its place.
  const Vec2 a(500, 500), v(10, 0);
  int t = 1;
  for (; t <= 30; ++t) REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + std::min(t - 1, 29) * v})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  // Offered from t = 3: seen 333 times at t = 335, forgotten at the 334th.
  for (; t <= 335; ++t) REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + 29.0 * v})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  CHECK(f.birth_places().front().scans_seen == 333);
  REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + 29.0 * v})) == std::nullopt);
  CHECK(f.birth_places().empty());
  // The filter goes on without places, and learns the next one where a new object begins.
  for (++t; t <= 340; ++t) REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + 29.0 * v})) == std::nullopt);
  CHECK(f.birth_places().empty());
  const Vec2 c(1400, 1400);
  for (int k = 0; k < 3; ++k, ++t)
    REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + 29.0 * v, c + k * v})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  CHECK(f.birth_places().front().at_m == c);
  CHECK(f.birth_places().front().scans_seen <= 1);
}

TEST_CASE("an object entering at a given place is a track at its first detection, closed form", "[birth]") {
  // The demo scene's model (2 km square seen whole, kappa = 30 / 2000^2, P_D 0.98, r_b 0.03)
  // with one place given; one detection 12 m from it at the next scan.
  Mission m = bench::demo_mission();
  const Vec2 place(600, 700), z = place + Vec2(12, 0);
  m.birth.places_m = {place};
  REQUIRE(!m.validate());
  GlmbFilter f = empty_filter(m);
  REQUIRE(f.step(test::scan_at(1, Vec2(1000, 1000), {z})) == std::nullopt);
  const Lmb lmb = to_lmb(f.belief());
  const double L = ratio(m, 12.0);
  const double r = after_detection(m.birth.r_b, L, m.sensor.p_d);
  CHECK(r > 0.5);
  // The place's candidate is labelled after its tick's detections (one): b1:1.
  const Label at_place = Label::birth(1, 1);
  CHECK_THAT(existence(lmb, at_place), WithinAbs(r, 1e-9));
  const auto est = estimate(f.belief(), lmb);
  REQUIRE(est.size() == 1);
  CHECK(est.front().label == at_place);
  CHECK((est.front().moments.pos_mean() - z).norm() < 6.0);
  // The detection the place explains is an adaptive birth only for what it leaves unexplained:
  // r_b (1 - r_U(z)), r_U(z) the weight of the place birth detected.
  REQUIRE(f.pending_births().size() == 1);
  const double assigned = m.birth.r_b * L / (1.0 - m.birth.r_b * m.sensor.p_d + m.birth.r_b * L);
  CHECK_THAT(std::exp(f.pending_births().front().log_r), WithinRel(m.birth.r_b * (1.0 - assigned), 1e-9));

  // Told no place, the same detection is a candidate only: nothing in the estimate.
  GlmbFilter none = empty_filter(bench::demo_mission());
  REQUIRE(none.step(test::scan_at(1, Vec2(1000, 1000), {z})) == std::nullopt);
  CHECK(estimate(none.belief(), to_lmb(none.belief())).empty());
}

TEST_CASE("a place is a birth only where the sensor sees it", "[birth]") {
  // A 120 m sensor disc at (1000, 1000); one place under it, one 700 m away; an empty scan.
  Mission m = bench::demo_mission();
  m.sensor.r_in = 80.0;
  m.sensor.r_out = 120.0;
  m.sensor.clutter_rate = 0.01;
  m.birth.places_m = {Vec2(1000, 1050), Vec2(1500, 1500)};
  REQUIRE(!m.validate());
  GlmbFilter f = empty_filter(m);
  REQUIRE(f.step(test::scan_at(1, Vec2(1000, 1000))) == std::nullopt);
  const Lmb lmb = to_lmb(f.belief());
  // The one it sees was born and missed, or not born: r_b (1 - P_D) / (1 - r_b P_D).
  const double r = m.birth.r_b * (1.0 - m.sensor.p_d) / (1.0 - m.birth.r_b * m.sensor.p_d);
  CHECK_THAT(existence(lmb, Label::birth(1, 0)), WithinRel(r, 1e-9));
  // The other is no birth at all: nothing of it in the belief.
  CHECK(existence(lmb, Label::birth(1, 1)) == 0.0);
  CHECK(lmb.components.size() == 1);
}

TEST_CASE("a place is learnt where an adaptive birth became a track, and the next object there is a track at its first detection", "[birth]") {
  Mission m = bench::demo_mission();
  m.birth.learn_places = true;
  REQUIRE(!m.validate());
  GlmbFilter f = empty_filter(m);
  // An object first seen at A at t = 1, moving 10 m a step in x: a candidate of r_b (it is the
  // only unexplained detection), a track at its second detection (r_b L / ..., L = 57).
  const Vec2 a(500, 500), v(10, 0);
  for (int t = 1; t <= 3; ++t) REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + (t - 1) * v})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  CHECK(f.birth_places().front().at_m == a);  // the measurement it was born from
  CHECK(f.birth_places().front().starts == 1);
  CHECK(!f.birth_places().front().given);
  // Later steps keep the object as a track and learn no more places.
  for (int t = 4; t <= 19; ++t) REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), {a + (t - 1) * v})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  CHECK(f.birth_places().front().scans_seen == 17);  // learnt at t = 2, offered from t = 3
  // A second object enters at A + (0, 8) at t = 20, the first 190 m away: the place is a birth
  // of min(r_b, 1 / 18) = r_b, and one detection makes it a track.
  const Vec2 b = a + Vec2(0, 8);
  REQUIRE(f.step(test::scan_at(20, Vec2(1000, 1000), {a + 19.0 * v, b})) == std::nullopt);
  const Lmb lmb = to_lmb(f.belief());
  const auto est = estimate(f.belief(), lmb);
  REQUIRE(est.size() == 2);
  // Its label is this step's place candidate, b20:2 (after t = 20's two detections), and its
  // existence the closed form's but for the share the place's earlier births take: the one of
  // t = 19, born and missed in 0.6% of the belief, can explain the detection too.
  const double r = after_detection(m.birth.r_b, ratio(m, 8.0), m.sensor.p_d);
  const auto at_b = std::find_if(est.begin(), est.end(), [&](const Estimate& e) { return e.label == Label::birth(20, 2); });
  REQUIRE(at_b != est.end());
  CHECK((at_b->moments.pos_mean() - b).norm() < 6.0);
  CHECK(at_b->r > 0.5);
  CHECK_THAT(at_b->r, WithinAbs(r, 0.01));
  // It becomes a track at the place: its start joins the place (the place stays at A).
  REQUIRE(f.step(test::scan_at(21, Vec2(1000, 1000), {a + 20.0 * v, b})) == std::nullopt);
  REQUIRE(f.birth_places().size() == 1);
  CHECK(f.birth_places().front().starts == 2);
  CHECK(f.birth_places().front().at_m == a);

  // Not learning (the default), the second object is a candidate at t = 20: one track only.
  Mission plain = bench::demo_mission();
  GlmbFilter g = empty_filter(plain);
  for (int t = 1; t <= 19; ++t) REQUIRE(g.step(test::scan_at(t, Vec2(1000, 1000), {a + (t - 1) * v})) == std::nullopt);
  REQUIRE(g.step(test::scan_at(20, Vec2(1000, 1000), {a + 19.0 * v, b})) == std::nullopt);
  CHECK(estimate(g.belief(), to_lmb(g.belief())).size() == 1);
  CHECK(g.birth_places().empty());
}

TEST_CASE("birth places change nothing when a mission has none", "[birth]") {
  // The default (no places, nothing learnt) is the filter as it was: the same scans give the
  // same belief as a mission that lists places the sensor never sees.
  Mission seen_never = bench::demo_mission();
  seen_never.sensor.r_in = 80.0;
  seen_never.sensor.r_out = 120.0;
  Mission plain = seen_never;
  seen_never.birth.places_m = {Vec2(1900, 1900)};
  GlmbFilter f = empty_filter(plain), g = empty_filter(seen_never);
  for (int t = 1; t <= 5; ++t) {
    const std::vector<Vec2> z{Vec2(1000 + 5.0 * t, 1000), Vec2(950, 1040 - 3.0 * t)};
    REQUIRE(f.step(test::scan_at(t, Vec2(1000, 1000), z)) == std::nullopt);
    REQUIRE(g.step(test::scan_at(t, Vec2(1000, 1000), z)) == std::nullopt);
  }
  const Lmb a = to_lmb(f.belief()), b = to_lmb(g.belief());
  REQUIRE(a.components.size() == b.components.size());
  for (std::size_t i = 0; i < a.components.size(); ++i) {
    CHECK(a.components[i].label == b.components[i].label);
    CHECK(a.components[i].r == b.components[i].r);
  }
}

TEST_CASE("a place's birth label is never a detection's, on the first update without prediction too", "[birth]") {
  // The first scan at the belief's own time: no prediction, and this tick's detections make the
  // candidates b0:0 and b0:1 (for the next tick); the place's candidate of this tick is b0:2.
  Mission m = bench::demo_mission();
  const Vec2 place(600, 700);
  m.birth.places_m = {place};
  GlmbFilter f = empty_filter(m);
  const std::vector<Vec2> z{place + Vec2(3, 0), Vec2(1500, 300)};
  REQUIRE(f.step(test::scan_at(0, Vec2(1000, 1000), z)) == std::nullopt);
  CHECK(existence(to_lmb(f.belief()), Label::birth(0, 2)) > 0.5);
  REQUIRE(f.pending_births().size() == 2);
  CHECK(f.pending_births()[0].label == Label::birth(0, 0));
  CHECK(f.pending_births()[1].label == Label::birth(0, 1));
  // The next update holds the place's track and the candidates together: no hypothesis holds a
  // label twice.
  REQUIRE(f.step(test::scan_at(1, Vec2(1000, 1000), z)) == std::nullopt);
  for (const Glmb& fa : f.belief().factors)
    for (const Hypothesis& h : fa.hyps)
      for (std::size_t i = 1; i < h.tracks.size(); ++i)
        for (std::size_t k = 0; k < i; ++k)
          CHECK(fa.tracks[static_cast<std::size_t>(h.tracks[i])].label != fa.tracks[static_cast<std::size_t>(h.tracks[k])].label);
  // The place's candidate of tick 2 (one detection) is b2:1.
  REQUIRE(f.step(test::scan_at(2, Vec2(1000, 1000), {place + Vec2(0, 2)})) == std::nullopt);
  CHECK(existence(to_lmb(f.belief()), Label::birth(2, 1)) > 0.0);
}
