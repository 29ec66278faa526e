// The workspace and its search-area polygon: validation, containment and clamping, uniform
// draws, lawnmower lanes over the polygon, and simulated missions that keep the agent inside.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "engine/models/workspace.h"
#include "engine/planning/coverage_path.h"
#include "engine/simulation/simulation.h"
#include "tests/support/test_support.h"

using namespace unisat;

namespace {

/// An L in a 1000 x 1000 rectangle: [100, 900] x [100, 400] and [100, 400] x [400, 900].
Workspace l_shape() {
  Workspace ws;
  ws.width_m = 1000;
  ws.height_m = 1000;
  ws.boundary_m = {{100, 100}, {900, 100}, {900, 400}, {400, 400}, {400, 900}, {100, 900}};
  return ws;
}

}  // namespace

TEST_CASE("a workspace's boundary is validated and named", "[workspace]") {
  CHECK_FALSE(Workspace{}.validate());
  CHECK_FALSE(l_shape().validate());
  Workspace out = l_shape();
  out.boundary_m[2] = Vec2(1000.5, 400);
  REQUIRE(out.validate());
  CHECK(out.validate()->field == "/boundary/2");
  CHECK(out.validate()->reason == "must lie inside [0, width] x [0, height]");
  Workspace bowtie = l_shape();
  bowtie.boundary_m = {{0, 0}, {100, 100}, {100, 0}, {0, 100}};
  CHECK(bowtie.validate()->field == "/boundary");
  CHECK(bowtie.validate()->reason == "is self-intersecting");
  Workspace two = l_shape();
  two.boundary_m.resize(2);
  CHECK(two.validate()->reason == "needs at least 3 vertices");
  Workspace nan = l_shape();
  nan.boundary_m[4] = Vec2(std::nan(""), 5);
  CHECK(nan.validate()->field == "/boundary/4");
}

TEST_CASE("containment and clamping follow the polygon, and without one the rectangle", "[workspace]") {
  const Workspace ws = l_shape();
  CHECK(ws.contains(Vec2(200, 800)));
  CHECK(ws.contains(Vec2(800, 200)));
  CHECK_FALSE(ws.contains(Vec2(800, 800)));  // the L's notch
  CHECK_FALSE(ws.contains(Vec2(50, 50)));
  CHECK(ws.contains(Vec2(400, 650)));        // on an edge
  const Vec2 c = ws.clamp(Vec2(800, 800));
  CHECK(ws.contains(c));
  CHECK(std::abs((c - Vec2(800, 800)).norm() - 400.0) < 1e-9);  // nearest: (800, 400) or (400, 800)
  CHECK(ws.clamp(Vec2(200, 300)) == Vec2(200, 300));
  CHECK(ws.clamp(Vec2(-50, 300)) == Vec2(100, 300));
  const Workspace::Bounds b = ws.bounds();
  CHECK((b.x_min == 100 && b.y_min == 100 && b.x_max == 900 && b.y_max == 900));

  const Workspace rect;
  CHECK(rect.clamp(Vec2(-5, 5000)) == Vec2(0, rect.height_m));
  CHECK(rect.contains(Vec2(0, 0)));
  CHECK_FALSE(rect.contains(Vec2(-1e-9, 0)));
}

TEST_CASE("uniform draws cover the search area, and without a polygon they are the old two draws", "[workspace]") {
  const Workspace rect;
  Rng a(11), b(11);
  const Vec2 p = rect.sample_uniform(a, 5.0);
  const double y = b.uniform(5.0, rect.height_m - 5.0);  // y first, as before
  const double x = b.uniform(5.0, rect.width_m - 5.0);
  CHECK(p == Vec2(x, y));
  CHECK(a.next_u64() == b.next_u64());  // and nothing else drawn

  const Workspace ws = l_shape();
  Rng r(2);
  int east_arm = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec2 q = ws.sample_uniform(r);
    REQUIRE(ws.contains(q));
    if (q.x() > 400) ++east_arm;
  }
  // The east arm is 500 x 300 of the L's 800 x 300 + 300 x 500 = 390 000 m^2.
  CHECK(std::abs(east_arm / 4000.0 - 150000.0 / 390000.0) < 0.03);
}

TEST_CASE("lawnmower lanes span the polygon at their y, and over the rectangle they are unchanged", "[workspace]") {
  const Workspace ws = l_shape();
  const auto wp = lawnmower_waypoints(ws, Vec2(150, 150), 100, 2 * lawnmower_lanes(ws, 100));
  CHECK(lawnmower_lanes(ws, 100) == 8);
  REQUIRE(wp.size() == 32);
  for (const Vec2& p : wp) REQUIRE(ws.contains(p));
  CHECK(wp[0] == Vec2(150, 150));  // the first lane, at y_min + spacing / 2
  CHECK(wp[1] == Vec2(900, 150));  // its east end: the start is in the west half
  CHECK(wp[7] == Vec2(100, 450));  // lane 4 (y = 450) is in the L's west arm: x in [100, 400]
  CHECK(wp[9] == Vec2(400, 550));

  // The rectangle: lanes at spacing/2 + k spacing from 0 to width, as the planners flew them.
  const Workspace rect;
  const auto r = lawnmower_waypoints(rect, Vec2(700, 10), 200, 3);
  REQUIRE(r.size() == 6);
  CHECK(r[0] == Vec2(700, 100));
  CHECK(r[1] == Vec2(0, 100));
  CHECK(r[2] == Vec2(0, 300));
  CHECK(r[3] == Vec2(rect.width_m, 300));
  CHECK(r[5] == Vec2(0, 500));
}

TEST_CASE("a simulated mission over a polygon keeps the agent and the truth inside it", "[workspace]") {
  for (const char* planner : {"unisat", "lawnmower", "random"}) {
    SimulationSetup s;
    s.scenario.name = "L";
    Mission& m = s.scenario.mission;
    m.workspace = l_shape();
    m.agents[0].start_m = Vec2(150, 150);
    m.prior.clusters.push_back(test::gaussian_cluster("a", Vec2(700, 250), 40, {0.2, 0.5, 0.3}));
    m.prior.clusters.push_back(test::gaussian_cluster("b", Vec2(250, 800), 60, {0.5, 0.5}));
    m.filter.particles = 200;
    m.duration_steps = 80;
    s.scenario.truth = m.prior;
    s.scenario.random_start = std::string(planner) == "random";
    s.planner = planner;
    s.seed = 5;
    REQUIRE_FALSE(s.validate());
    Simulation sim(s);
    int steps = 0;
    while (!sim.done()) {
      const StepRecord& r = sim.step();
      INFO(planner << " step " << r.t);
      REQUIRE(m.workspace.contains(r.agents[0].agent_m));
      for (const TruthObject& o : r.truth) REQUIRE(m.workspace.contains(o.pos()));
      for (const PlanCandidate& c : r.agents[0].plan.candidates)
        for (const Vec2& p : c.path) REQUIRE(m.workspace.contains(p));
      ++steps;
    }
    CHECK(steps == 80);
  }
}

TEST_CASE("a team's lane bands split the lanes south to north, sizes within one", "[workspace][team]") {
  CHECK(team_lane_band(8, 0, 1).first == 0);
  CHECK(team_lane_band(8, 0, 1).count == 8);
  for (int lanes : {1, 2, 7, 8, 9}) {
    for (int team = 1; team <= 8; ++team) {
      INFO(lanes << " lanes, team " << team);
      int next = 0, lo = lanes, hi = 0;
      for (int a = 0; a < team; ++a) {
        const LaneBand b = team_lane_band(lanes, a, team);
        CHECK(b.count >= 1);
        if (team <= lanes) {
          CHECK(b.first == next);  // contiguous, in order, covering every lane once
          next = b.first + b.count;
          lo = std::min(lo, b.count);
          hi = std::max(hi, b.count);
        } else {
          CHECK(b.first == a % lanes);
          CHECK(b.count == 1);
        }
      }
      if (team <= lanes) {
        CHECK(next == lanes);
        CHECK(hi - lo <= 1);
      }
    }
  }
}

TEST_CASE("a band's sweep flies only its lanes, and the whole band is the area's sweep", "[workspace][team]") {
  const Workspace rect;
  const int lanes = lawnmower_lanes(rect, 200);
  REQUIRE(lanes == 7);
  CHECK(lawnmower_waypoints(rect, Vec2(700, 10), 200, 20, LaneBand{0, lanes}) == lawnmower_waypoints(rect, Vec2(700, 10), 200, 20));
  // Lanes 4-6 (y 900, 1100, 1230 clamped to the top) from a start in the south: the sweep
  // begins at lane 4 and turns at 6 and 4.
  const auto wp = lawnmower_waypoints(rect, Vec2(700, 10), 200, 6, LaneBand{4, 3});
  REQUIRE(wp.size() == 12);
  CHECK(wp[0] == Vec2(700, 900));
  std::vector<double> ys;
  for (std::size_t k = 0; k < wp.size(); k += 2) ys.push_back(wp[k].y());
  CHECK(ys == std::vector<double>{900, 1100, std::min(rect.height_m, 1300.0), 1100, 900, 1100});
  // A band of one lane: flown back and forth.
  const auto one = lawnmower_waypoints(rect, Vec2(700, 10), 200, 3, LaneBand{2, 1});
  REQUIRE(one.size() == 6);
  for (const Vec2& p : one) CHECK(p.y() == 500);
  CHECK(one[1].x() != one[3].x());
}
