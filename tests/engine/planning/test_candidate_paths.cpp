// Goal-directed candidate paths (engine/planning/candidate_paths.h): the goals read off the
// belief (areas with unfound mass, groups of found tracks), and the paths to them: straight at
// the agent's speed, then hovering or orbiting, inside the workspace.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/belief/glmb_filter.h"
#include "engine/planning/candidate_paths.h"
#include "tests/support/test_support.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

namespace {

Workspace square() {
  Workspace ws;
  ws.width_m = 1000;
  ws.height_m = 1000;
  return ws;
}

/// A found object (a GM estimate) at `at`.
Estimate found_at(Label l, Vec2 at) {
  Estimate e;
  e.label = l;
  e.kind = TrackKind::Gm;
  e.moments.mean << at.x(), at.y(), 0, 0;
  e.r = 1.0;
  return e;
}

}  // namespace

TEST_CASE("hover_path flies straight to the goal at the agent's speed and stays there", "[candidates]") {
  const auto p = hover_path(square(), Vec2(100, 100), Vec2(400, 500), 10.0, 80);
  REQUIRE(p.size() == 80);
  // 500 m away: 50 steps, then hovering.
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 prev = k == 0 ? Vec2(100, 100) : p[k - 1];
    CHECK((p[k] - prev).norm() <= 10.0 + 1e-9);
  }
  CHECK_THAT((p[48] - Vec2(400, 500)).norm(), WithinAbs(10.0, 1e-9));
  for (std::size_t k = 49; k < p.size(); ++k) CHECK(p[k] == Vec2(400, 500));
  CHECK(steps_to(AgentModel(AgentParams{}, square(), 1.0), 1.0, Vec2(100, 100), Vec2(400, 500)) == 50);
  // A goal outside the workspace is approached as far as the border.
  const auto q = hover_path(square(), Vec2(900, 500), Vec2(1300, 500), 10.0, 60);
  CHECK(q.back() == Vec2(1000, 500));
  // A standing agent stays.
  for (const Vec2& x : hover_path(square(), Vec2(100, 100), Vec2(400, 500), 0.0, 5)) CHECK(x == Vec2(100, 100));
}

TEST_CASE("orbit_path reaches the circle about the goal and flies round it at the same speed", "[candidates]") {
  const Vec2 goal(500, 500);
  const double r = 80.0;
  const auto p = orbit_path(square(), Vec2(100, 500), goal, r, 10.0, 200);
  REQUIRE(p.size() == 200);
  // 320 m to the circle's nearest point (420, 500): 32 steps; then 168 steps on the circle.
  CHECK(p[31] == Vec2(420, 500));
  double turned = 0.0;
  for (std::size_t k = 32; k < p.size(); ++k) {
    CHECK_THAT((p[k] - goal).norm(), WithinAbs(r, 1e-9));
    CHECK((p[k] - p[k - 1]).norm() <= 10.0 + 1e-9);  // a chord of a 10 m arc
    turned += 10.0 / r;
  }
  CHECK(turned > 2 * M_PI);  // at least once round
  for (std::size_t k = 0; k < p.size(); ++k) CHECK(square().contains(p[k]));
  // Near a border the orbit is clipped to the workspace.
  for (const Vec2& x : orbit_path(square(), Vec2(30, 30), Vec2(40, 40), r, 10.0, 100)) CHECK(square().contains(x));
}

TEST_CASE("held paths hold their last point to the horizon", "[candidates]") {
  CHECK(held({Vec2(1, 1), Vec2(2, 2)}, Vec2(0, 0), 4) == std::vector<Vec2>{{1, 1}, {2, 2}, {2, 2}, {2, 2}});
  CHECK(held({}, Vec2(5, 5), 2) == std::vector<Vec2>{{5, 5}, {5, 5}});
  CHECK(held({Vec2(1, 1), Vec2(2, 2)}, Vec2(0, 0), 1).size() == 2);
}

TEST_CASE("the goals are the areas with unfound mass and the groups of found tracks", "[candidates]") {
  Mission m = test::small_mission({0.0, 0.5, 0.5}, 30.0);
  m.prior.clusters.push_back(test::gaussian_cluster("far", Vec2(200, 900), 20, {0.0, 1.0}));
  m.prior.clusters.push_back(test::gaussian_cluster("empty", Vec2(900, 200), 20, {1.0}));
  m.filter.particles = 400;
  GlmbFilter f(m, 3);
  const Lmb lmb = to_lmb(f.belief());
  const std::vector<Estimate> found{found_at(Label::birth(4, 0), Vec2(100, 100)), found_at(Label::birth(4, 1), Vec2(200, 150)),
                                    found_at(Label::birth(5, 0), Vec2(900, 900))};
  const auto goals = goal_candidates(lmb, found, m.prior, m.sensor);
  // centre (1.5 expected), far (1), no "empty" (nothing expected); then two groups: the two
  // tracks 112 m apart (within 2 r_in = 160 m) and the lone one.
  REQUIRE(goals.size() == 4);
  CHECK(goals[0].kind == Goal::Kind::Area);
  CHECK(goals[0].name == "centre");
  CHECK_THAT(goals[0].mass, WithinAbs(1.5, 1e-9));
  CHECK((goals[0].at_m - Vec2(600, 600)).norm() < 5.0);
  CHECK_THAT(goals[0].spread_m, WithinAbs(30.0, 3.0));
  CHECK(goals[1].name == "far");
  CHECK_THAT(goals[1].mass, WithinAbs(1.0, 1e-9));
  CHECK(goals[2].kind == Goal::Kind::Tracks);
  CHECK(goals[2].name == "found 1");
  CHECK(goals[2].mass == 2.0);
  CHECK((goals[2].at_m - Vec2(150, 125)).norm() < 1e-9);
  CHECK_THAT(goals[2].spread_m, WithinAbs(std::hypot(50.0, 25.0), 1e-9));
  CHECK(goals[3].name == "found 2");
  CHECK(goals[3].at_m == Vec2(900, 900));

  SECTION("an area whose unfound mass is below the bound is no goal, and the caps hold") {
    GoalParams gp;
    gp.min_area_mass = 1.2;
    gp.max_track_groups = 1;
    const auto few = goal_candidates(lmb, found, m.prior, m.sensor, gp);
    REQUIRE(few.size() == 2);
    CHECK(few[0].name == "centre");
    CHECK(few[1].name == "found 1");  // the larger group
    gp.max_areas = 0;
    CHECK(goal_candidates(lmb, found, m.prior, m.sensor, gp).size() == 1);
  }
}
