// The search readout (POA, POD, POS per area, P(all found)) against closed forms and
// against the joint GLMB.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "engine/belief/factored_glmb.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/belief/search_areas.h"
#include "engine/loop/mission_engine.h"
#include "tests/support/test_support.h"

using namespace unisat;
using unisat::test::scan_at;
using Catch::Matchers::WithinAbs;

namespace {

/// Two clusters 1.5 km apart: the sensor (r_out 120 m by default) sees one at a time. Their
/// 12 m spread keeps every particle inside r_in (80 m) of the centre and the clouds above
/// the GM threshold (10 m: a tighter cloud becomes a GM track, a found object, at once).
Mission two_clusters(std::vector<double> rho_a, std::vector<double> rho_b) {
  Mission m = test::small_mission(std::move(rho_a), 12.0);
  m.workspace.width_m = m.workspace.height_m = 2400.0;
  m.prior.clusters.push_back(test::gaussian_cluster("far", Vec2(2100, 2100), 12.0, std::move(rho_b)));
  m.survival = 1.0;
  m.birth.enabled = false;
  return m;
}

/// P(no SMC label) of one GLMB.
double p_no_smc(const Glmb& g) {
  double p = 0.0, total = 0.0;
  for (const auto& h : g.hyps) {
    bool any = false;
    for (int i : h.tracks) any = any || g.tracks[static_cast<std::size_t>(i)].kind() == TrackKind::Smc;
    total += std::exp(h.log_w);
    if (!any) p += std::exp(h.log_w);
  }
  return p / total;
}

}  // namespace

TEST_CASE("the start: POA = 1 - rho(0), E = E0, POD = 0, nothing found", "[search]") {
  const Mission m = two_clusters({0.2, 0.5, 0.3}, {0.6, 0.4});
  GlmbFilter f(m, 3);
  const SearchStatus s = search_status(f.belief(), m.prior);
  REQUIRE(s.areas.size() == 2);
  CHECK(s.areas[0].name == "centre");
  CHECK_THAT(s.areas[0].poa_start, WithinAbs(0.8, 1e-12));
  CHECK_THAT(s.areas[0].poa, WithinAbs(0.8, 1e-12));
  CHECK_THAT(s.areas[0].expected_start, WithinAbs(1.1, 1e-12));
  CHECK_THAT(s.areas[0].expected, WithinAbs(1.1, 1e-12));
  CHECK_THAT(s.areas[0].pod(), WithinAbs(0.0, 1e-12));
  CHECK_THAT(s.areas[1].poa, WithinAbs(0.4, 1e-12));
  CHECK_THAT(s.p_all_found, WithinAbs(0.2 * 0.6, 1e-12));
  CHECK_THAT(s.expected_remaining, WithinAbs(1.1 + 0.4, 1e-12));
  CHECK(s.found_prior == 0.0);
}

TEST_CASE("an empty scan over a fully covered cluster: POA = 1 - p(0), p(n) ~ rho(n) (1 - P_D)^n", "[search]") {
  const std::vector<double> rho{0.1, 0.2, 0.3, 0.4};
  Mission m = two_clusters(rho, {0.5, 0.5});
  GlmbFilter f(m, 7);
  REQUIRE(f.step(scan_at(0, Vec2(600, 600))) == std::nullopt);
  const double q = 1.0 - m.sensor.p_d;
  std::vector<double> p{rho[0], rho[1] * q, rho[2] * q * q, rho[3] * q * q * q};
  double z = 0.0, e = 0.0;
  for (double x : p) z += x;
  for (std::size_t n = 0; n < p.size(); ++n) e += static_cast<double>(n) * p[n] / z;
  const SearchStatus s = search_status(f.belief(), m.prior);
  CHECK_THAT(s.areas[0].poa, WithinAbs(1.0 - p[0] / z, 1e-9));
  CHECK_THAT(s.areas[0].expected, WithinAbs(e, 1e-9));
  CHECK_THAT(s.areas[0].pod(), WithinAbs(1.0 - e / 2.0, 1e-9));  // E0 = 0.2 + 0.6 + 1.2
  CHECK_THAT(s.areas[0].pod_negative(), WithinAbs(s.areas[0].pod(), 1e-12));  // nothing found
  CHECK_THAT(s.areas[0].pos(), WithinAbs(0.9 * s.areas[0].pod(), 1e-12));
  // Two independent clusters: P(all found) = P(N_a = 0) P(N_b = 0); the unseen one is its prior.
  CHECK_THAT(s.areas[1].poa, WithinAbs(0.5, 1e-12));
  CHECK_THAT(s.p_all_found, WithinAbs(p[0] / z * 0.5, 1e-9));
}

TEST_CASE("a detection moves its own area's POD by detection and leaves the other's alone", "[search]") {
  Mission m = two_clusters({0.0, 1.0}, {0.3, 0.7});
  m.sensor.clutter_rate = 1e-6;  // the detection is almost surely the object
  GlmbFilter f(m, 11);
  REQUIRE(f.step(scan_at(0, Vec2(600, 600), {Vec2(601, 599)})) == std::nullopt);
  const SearchStatus s = search_status(f.belief(), m.prior);
  CHECK(s.areas[0].found > 0.99);
  CHECK(s.areas[0].pod_detection() > 0.99);
  CHECK(s.areas[0].pod() > 0.99);
  CHECK(s.areas[0].poa < 0.01);
  CHECK_THAT(s.areas[1].found, WithinAbs(0.0, 1e-12));
  CHECK_THAT(s.areas[1].pod(), WithinAbs(0.0, 1e-12));
  CHECK_THAT(s.areas[1].poa, WithinAbs(0.7, 1e-12));
  CHECK_THAT(s.found_prior, WithinAbs(s.areas[0].found, 1e-12));
  CHECK_THAT(s.found_outside, WithinAbs(0.0, 1e-12));
}

TEST_CASE("the readout is consistent with the joint GLMB and the LMB", "[search]") {
  Mission m = two_clusters({0.2, 0.4, 0.4}, {0.5, 0.3, 0.2});
  m.birth.enabled = true;
  GlmbFilter f(m, 5);
  // Scans that couple the clusters' tracks now and then, with births from a stray detection.
  for (int t = 0; t < 12; ++t) {
    std::vector<Vec2> z;
    if (t % 3 == 0) z.push_back(Vec2(600 + t, 600));
    if (t == 4) z.push_back(Vec2(300, 300));
    REQUIRE(f.step(scan_at(t, t % 2 ? Vec2(600, 600) : Vec2(2100, 2100), z)) == std::nullopt);
  }
  const SearchStatus s = search_status(f.belief(), m.prior);
  double sum_e = 0.0;
  for (const auto& a : s.areas) sum_e += a.expected;
  CHECK_THAT(s.expected_remaining, WithinAbs(sum_e, 1e-12));
  const Glmb joint = joint_glmb(f.belief(), 1 << 20);
  CHECK_THAT(s.p_all_found, WithinAbs(p_no_smc(joint), 1e-9));
  // The LMB form: E_c and found_c are exact first moments of the same belief.
  const SearchStatus l = search_status(to_lmb(f.belief()), m.prior);
  for (std::size_t c = 0; c < s.areas.size(); ++c) {
    CHECK_THAT(l.areas[c].expected, WithinAbs(s.areas[c].expected, 1e-9));
    CHECK_THAT(l.areas[c].found, WithinAbs(s.areas[c].found, 1e-9));
  }
  CHECK_THAT(l.found_outside, WithinAbs(s.found_outside, 1e-9));
}

TEST_CASE("the stop rule fires on the first bound met and names it", "[search]") {
  SearchStatus s;
  s.p_all_found = 0.96;
  s.expected_remaining = 0.2;
  StopRule r;
  CHECK_FALSE(stop_reason(r, s));
  r.p_all_found = 0.95;
  REQUIRE(stop_reason(r, s));
  CHECK(stop_reason(r, s)->find("p_all_found") != std::string::npos);
  r.p_all_found = 0.97;
  CHECK_FALSE(stop_reason(r, s));
  r.expected_remaining = 0.2;
  REQUIRE(stop_reason(r, s));
  CHECK(stop_reason(r, s)->find("expected_remaining") != std::string::npos);
  r.p_all_found = 1.5;
  REQUIRE(r.validate());
  CHECK(r.validate()->field == "/p_all_found");
  r.p_all_found.reset();
  r.expected_remaining = -0.1;
  REQUIRE(r.validate());
  CHECK(r.validate()->field == "/expected_remaining");
}

TEST_CASE("a mission with a stop rule stops at the tick it fires", "[search]") {
  Mission m = two_clusters({0.5, 0.5}, {0.95, 0.05});  // P(all found) tends to 0.95
  m.stop.p_all_found = 0.9;
  MissionEngine engine(m, "unisat", PlannerParams{}, 1);
  EngineStep out;
  // Empty scans over the first cluster: P(N_a = 0) rises by 1 / (1 - P_D) odds each scan.
  int fired = -1;
  for (int t = 0; t < 10 && fired < 0; ++t) {
    REQUIRE_FALSE(engine.step(scan_at(t, Vec2(600, 600)), out));
    if (out.stop) fired = t;
  }
  REQUIRE(fired >= 0);
  CHECK(out.search.p_all_found >= 0.9);
  CHECK(out.stop->find("at tick " + std::to_string(fired)) != std::string::npos);
  CHECK(engine.stopped() == out.stop);
}

TEST_CASE("the multi-objective baseline reads the search from an assessment belief", "[search]") {
  const Mission m = two_clusters({0.5, 0.5}, {0.9, 0.1});
  MissionEngine base(m, "multiobjective", PlannerParams{}, 1);
  MissionEngine uni(m, "unisat", PlannerParams{}, 1);
  EngineStep a, b;
  REQUIRE_FALSE(base.step(scan_at(0, Vec2(600, 600)), a));
  REQUIRE_FALSE(uni.step(scan_at(0, Vec2(600, 600)), b));
  // Its own tracker starts empty; the readout still holds the prior's areas.
  CHECK(a.lmb.components.empty());
  CHECK_THAT(a.search.areas[0].poa, WithinAbs(b.search.areas[0].poa, 1e-9));
  CHECK_THAT(a.search.p_all_found, WithinAbs(b.search.p_all_found, 1e-9));
  // The plan's outlook: flying on predicts no less P(all found) than now.
  REQUIRE(b.outlook);
  CHECK(b.outlook->end.p_all_found >= b.outlook->now.p_all_found - 1e-12);
  CHECK(b.outlook->horizon == PlannerParams{}.horizon);
}
