// Simulated missions: the same seed gives the same run; the same seed gives the same world
// to every planner; the metric and bookkeeping hold together.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <map>
#include <set>

#include "engine/core/cancel.h"
#include "engine/planning/coverage_path.h"
#include "engine/simulation/simulation.h"
#include "tests/support/test_support.h"

using namespace unisat;

namespace {

SimulationSetup setup(const std::string& planner, std::uint64_t seed, int steps = 60) {
  SimulationSetup s;
  s.scenario.name = "test";
  s.scenario.mission.prior.clusters.push_back(test::gaussian_cluster("a", Vec2(400, 400), 40, {0.2, 0.5, 0.3}));
  s.scenario.mission.prior.clusters.push_back(test::gaussian_cluster("b", Vec2(800, 800), 40, {0.5, 0.5}));
  s.scenario.mission.filter.particles = 300;
  s.scenario.mission.duration_steps = steps;
  s.scenario.truth = s.scenario.mission.prior;
  s.planner = planner;
  s.seed = seed;
  return s;
}

std::vector<StepRecord> run(const SimulationSetup& s) {
  Simulation sim(s);
  std::vector<StepRecord> out;
  while (!sim.done()) out.push_back(sim.step());
  return out;
}

}  // namespace

TEST_CASE("the same seed gives the same run", "[simulation]") {
  for (const auto& planner : planner_names()) {
    const auto a = run(setup(planner, 7)), b = run(setup(planner, 7));
    REQUIRE(a.size() == 60);
    REQUIRE(b.size() == 60);
    for (std::size_t t = 0; t < a.size(); ++t) {
      CHECK(a[t].agents[0].agent_m == b[t].agents[0].agent_m);
      CHECK(a[t].agents[0].action == b[t].agents[0].action);
      CHECK(a[t].ospa2 == b[t].ospa2);
      CHECK(a[t].entropy == b[t].entropy);
      CHECK(a[t].scans.scans[0].detections_m == b[t].scans.scans[0].detections_m);
    }
  }
}

TEST_CASE("every planner flies over the same world for a seed", "[simulation]") {
  const auto a = run(setup("unisat", 11, 2)), b = run(setup("multiobjective", 11, 2));
  REQUIRE(a[0].truth.size() == b[0].truth.size());
  for (std::size_t i = 0; i < a[0].truth.size(); ++i) CHECK(a[0].truth[i].state == b[0].truth[i].state);
  CHECK(a[0].agents[0].agent_m == b[0].agents[0].agent_m);  // random start, same draw
  const auto c = run(setup("unisat", 12, 2));
  CHECK(c[0].agents[0].agent_m != a[0].agents[0].agent_m);
}

TEST_CASE("a run keeps its bookkeeping consistent", "[simulation]") {
  Simulation sim(setup("unisat", 3, 40));
  int replans = 0;
  double p_last = -1.0;
  while (!sim.done()) {
    const StepRecord& r = sim.step();
    p_last = r.search.p_all_found;
    CHECK(r.ospa2 >= 0.0);
    CHECK(r.ospa2 <= 50.0);
    CHECK(sim.mission().workspace.contains(r.agents[0].agent_m));
    replans += r.replanned ? 1 : 0;
    double s = 0;
    for (double p : r.cardinality) s += p;
    CHECK(s == Approx(1.0).margin(1e-9));
  }
  CHECK(replans == 4);
  const SimulationSummary sum = sim.summary();
  CHECK(sum.steps == 40);
  CHECK(sum.ospa2_curve.size() == 40);
  CHECK(sum.ospa2_final == sum.ospa2_curve.back());
  // Where the search got to: the last step's P(all found).
  CHECK(sum.p_all_found_final == p_last);
  CHECK(sum.p_all_found_final >= 0.0);
  CHECK(sum.p_all_found_final <= 1.0);
}

TEST_CASE("a cancel flag that is never set gives the same run bit for bit, and a set one throws", "[simulation][cancel]") {
  for (const std::string planner : {"unisat", "multiobjective"}) {
    const auto plain = run(setup(planner, 9, 30));
    Simulation sim(setup(planner, 9, 30));
    std::atomic<bool> never{false};
    std::vector<StepRecord> flagged;
    while (!sim.done()) flagged.push_back(sim.step(&never));
    REQUIRE(flagged.size() == plain.size());
    for (std::size_t t = 0; t < plain.size(); ++t) {
      CHECK(flagged[t].agents[0].agent_m == plain[t].agents[0].agent_m);
      CHECK(flagged[t].agents[0].action == plain[t].agents[0].action);
      CHECK(flagged[t].entropy == plain[t].entropy);
      CHECK(flagged[t].cardinality == plain[t].cardinality);
      CHECK(flagged[t].ospa2 == plain[t].ospa2);
      REQUIRE(flagged[t].agents[0].plan.candidates.size() == plain[t].agents[0].plan.candidates.size());
      for (std::size_t k = 0; k < plain[t].agents[0].plan.candidates.size(); ++k)
        CHECK(flagged[t].agents[0].plan.candidates[k].value == plain[t].agents[0].plan.candidates[k].value);
    }
  }
  Simulation sim(setup("unisat", 9, 30));
  std::atomic<bool> set{true};
  CHECK_THROWS_AS(sim.step(&set), Cancelled);
}

TEST_CASE("a team flies one world: the team of one's truth, every agent scanning, the same seed the same run", "[simulation][team]") {
  for (const char* planner : {"unisat", "multiobjective", "random"}) {
    INFO(planner);
    SimulationSetup one = setup(planner, 12, 40);
    SimulationSetup two = one;
    two.scenario = with_team(one.scenario, 2);
    REQUIRE(!two.validate());
    CHECK(two.scenario.name == "test/2 agents");
    const auto a = run(one), b = run(two), c = run(two);
    REQUIRE(a.size() == b.size());
    REQUIRE(b.size() == c.size());
    bool apart = false;
    for (std::size_t t = 0; t < a.size(); ++t) {
      REQUIRE(a[t].truth.size() == b[t].truth.size());
      for (std::size_t k = 0; k < a[t].truth.size(); ++k) CHECK(a[t].truth[k].pos() == b[t].truth[k].pos());
      REQUIRE(b[t].agents.size() == 2);
      REQUIRE(b[t].scans.scans.size() == 2);
      CHECK(b[t].scans.scans[1].agent == 1);
      CHECK(b[t].scans.scans[1].agent_m == b[t].agents[1].agent_m);
      apart = apart || (b[t].agents[0].agent_m - b[t].agents[1].agent_m).norm() > 1.0;
      CHECK(b[t].agents[0].agent_m == c[t].agents[0].agent_m);
      CHECK(b[t].agents[1].agent_m == c[t].agents[1].agent_m);
      CHECK(b[t].entropy == c[t].entropy);
      CHECK(b[t].ospa2 == c[t].ospa2);
    }
    // The random start draws each agent its own place; agent 0's is the team of one's.
    CHECK(a[0].agents[0].agent_m == b[0].agents[0].agent_m);
    CHECK(apart);
  }
}

TEST_CASE("a lawnmower team sweeps one band of lanes per aircraft, and together every lane", "[simulation][team]") {
  // 8 lanes 160 m apart (2 r_in) over the 1230 m height: the first aircraft sweeps lanes 0-3
  // (y 80..560), the second 4-7 (y 720..1200), both from the one start (600, 600).
  SimulationSetup s = setup("lawnmower", 3, 900);
  s.scenario.mission.agents[0].start_m = Vec2(600, 600);
  s.scenario.random_start = false;
  s.scenario = with_team(s.scenario, 2);
  REQUIRE(!s.validate());
  REQUIRE(lawnmower_lanes(s.scenario.mission.workspace, 160) == 8);
  const auto run2 = run(s);
  std::set<int> lanes[2];
  for (const StepRecord& r : run2) {
    if (r.t < 20) continue;  // on the way to the band's first lane
    for (int i = 0; i < 2; ++i) {
      const double y = r.agents[static_cast<std::size_t>(i)].agent_m.y();
      if (i == 0) CHECK(y <= 560.0 + 10.0);
      if (i == 1) CHECK(y >= 720.0 - 10.0);
      const double lane = (y - 80.0) / 160.0;
      if (std::abs(lane - std::round(lane)) < 0.05) lanes[i].insert(static_cast<int>(std::round(lane)));
    }
  }
  CHECK(lanes[0] == std::set<int>{0, 1, 2, 3});
  CHECK(lanes[1] == std::set<int>{4, 5, 6, 7});
}

namespace {

/// A world of `n` objects for sure in one wide cluster, with small filter clouds (the truth is
/// what these tests look at).
SimulationSetup crowd(std::uint64_t seed, int n, int steps) {
  SimulationSetup s;
  s.scenario.name = "crowd";
  std::vector<double> rho(static_cast<std::size_t>(n) + 1, 0.0);
  rho.back() = 1.0;
  s.scenario.mission.prior.clusters.push_back(test::gaussian_cluster("c", Vec2(600, 600), 150, rho));
  s.scenario.mission.filter.particles = 20;
  s.scenario.mission.birth.enabled = false;
  s.scenario.mission.duration_steps = steps;
  s.scenario.truth = s.scenario.mission.prior;
  s.planner = "random";
  s.seed = seed;
  return s;
}

}  // namespace

TEST_CASE("a world with P_S < 1 loses its objects at that rate, and its filter is told so", "[simulation][world]") {
  // Five seeded runs of 20 objects each, P_S = 0.99 a step: the objects left after t steps are
  // binomial(100, 0.99^t); the count at 100, 250 and 499 steps lies within 3 sigma of its mean.
  const int runs = 5, n = 20;
  std::map<int, int> alive{{100, 0}, {250, 0}, {499, 0}};
  int died = 0;
  for (int k = 0; k < runs; ++k) {
    SimulationSetup s = crowd(40 + static_cast<std::uint64_t>(k), n, 500);
    s.scenario.mission.survival = s.scenario.mission.prior_survival = 0.99;
    REQUIRE(!s.validate());
    Simulation sim(s);
    CHECK(sim.world_survival() == 0.99);
    CHECK(sim.filter().mission().survival == 0.99);
    std::size_t last = 0;
    while (!sim.done()) {
      const StepRecord& r = sim.step();
      if (r.t == 0) REQUIRE(r.truth.size() == static_cast<std::size_t>(n));
      if (r.t > 0) CHECK(r.truth.size() <= last);  // nothing is born in this world
      last = r.truth.size();
      if (alive.contains(r.t)) alive[r.t] += static_cast<int>(r.truth.size());
    }
    const SimulationSummary sum = sim.summary();
    CHECK(sum.truth == static_cast<int>(last));
    CHECK(sum.truth + sum.truth_died == n);
    died += sum.truth_died;
  }
  for (const auto& [t, count] : alive) {
    const double p = std::pow(0.99, t), total = runs * n;
    const double mean = total * p, sd = std::sqrt(total * p * (1 - p));
    INFO("t = " << t << ": " << count << " alive, binomial mean " << mean << " sd " << sd);
    CHECK(std::abs(count - mean) <= 3 * sd + 1e-9);
  }
  CHECK(died >= 90);  // 0.99^499 leaves 0.7% of them on average

  SECTION("P_S = 1: nothing dies, and the truth stream draws as before") {
    SimulationSetup s = crowd(41, n, 200);
    Simulation sim(s);
    CHECK(sim.world_survival() == 1.0);
    while (!sim.done()) CHECK(sim.step().truth.size() == static_cast<std::size_t>(n));
    CHECK(sim.summary().truth_died == 0);
  }
}

TEST_CASE("world and filter read the same survival and motion unless the scenario states a mismatch", "[simulation][world]") {
  // The truth's step-to-step displacement has the world's sigma: 0.1 m (the model's) by
  // default, 1 m when the scenario's truth says the objects walk while the filter is told 0.1.
  const auto spread = [](const SimulationSetup& s) {
    Simulation sim(s);
    std::vector<TruthObject> before;
    double sum2 = 0.0;
    int count = 0;
    while (!sim.done()) {
      const StepRecord& r = sim.step();
      if (!before.empty())
        for (std::size_t i = 0; i < r.truth.size(); ++i) {
          const Vec2 d = r.truth[i].pos() - before[i].pos();
          sum2 += d.squaredNorm() / 2.0;
          ++count;
        }
      before = r.truth;
    }
    return std::sqrt(sum2 / count);
  };
  SimulationSetup matched = crowd(7, 10, 150);
  REQUIRE(matched.scenario.mission.motion.sigma == 0.1);
  {
    Simulation sim(matched);
    CHECK(sim.world_motion().params().sigma == sim.filter().motion().params().sigma);
    CHECK(sim.world_motion().params().model == sim.filter().motion().params().model);
    CHECK(sim.world_survival() == sim.filter().mission().survival);
    CHECK(!matched.scenario.mismatched_world());
  }
  CHECK(spread(matched) == Approx(0.1).epsilon(0.1));

  SimulationSetup walking = matched;
  MotionParams w = matched.scenario.mission.motion;
  w.sigma = 1.0;
  walking.scenario.truth_motion = w;
  walking.scenario.truth_survival = 1.0;
  REQUIRE(!walking.validate());
  CHECK(walking.scenario.mismatched_world());
  {
    Simulation sim(walking);
    CHECK(sim.world_motion().params().sigma == 1.0);
    CHECK(sim.filter().motion().params().sigma == 0.1);  // what the filter is told
  }
  CHECK(spread(walking) == Approx(1.0).epsilon(0.1));

  SimulationSetup dying = matched;
  dying.scenario.truth_survival = 0.95;  // objects leave, the filter is told they do not
  Simulation sim(dying);
  CHECK(sim.world_survival() == 0.95);
  CHECK(sim.filter().mission().survival == 1.0);
  while (!sim.done()) sim.step();
  CHECK(sim.summary().truth_died > 0);
}

TEST_CASE("the agent flies its plan's chosen path, whatever the planner", "[simulation][planner]") {
  for (const auto& planner : planner_names()) {
    INFO(planner);
    SimulationSetup s = setup(planner, 5, 45);
    Simulation sim(s);
    PlanResult plan;
    int planned_at = 0;
    Vec2 at = Vec2::Zero();
    while (!sim.done()) {
      const StepRecord& r = sim.step();
      if (r.t > 0) {
        const auto& path = chosen_path(plan);
        const std::size_t k = static_cast<std::size_t>(r.t - 1 - planned_at);
        REQUIRE(k < path.size());
        CHECK(r.agents[0].agent_m == path[k]);
        CHECK((r.agents[0].agent_m - at).norm() <= s.scenario.mission.agents[0].speed_mps + 1e-9);
      }
      if (r.replanned) {
        plan = r.agents[0].plan;
        planned_at = r.t;
        CHECK(r.agents[0].action == plan.candidates[static_cast<std::size_t>(plan.best)].action);
      }
      at = r.agents[0].agent_m;
    }
  }
}

TEST_CASE("the stay share counts the plans whose path keeps the agent where it planned, and a lawnmower that flies its lanes hardly ever stays", "[simulation][planner]") {
  for (const auto& planner : planner_names()) {
    INFO(planner);
    const SimulationSetup s = setup(planner, 5, 120);
    Simulation sim(s);
    const double step_m = s.scenario.mission.agents[0].speed_mps * s.scenario.mission.motion.dt;
    std::vector<std::pair<int, AgentStep>> plans;  // (t, the agent's step) at every plan
    while (!sim.done()) {
      const StepRecord& r = sim.step();
      if (r.replanned) plans.emplace_back(r.t, r.agents[0]);
    }
    REQUIRE(plans.size() > 1);
    int hovering = 0;
    for (std::size_t i = 0; i < plans.size(); ++i) {
      // The agent flies the chosen path's first points until the next plan (the planner's interval).
      const int interval = plans[i < plans.size() - 1 ? i + 1 : i].first - plans[i < plans.size() - 1 ? i : i - 1].first;
      const auto& path = chosen_path(plans[i].second.plan);
      const std::size_t n = std::min<std::size_t>(path.size(), static_cast<std::size_t>(interval));
      bool stays = n > 0;
      for (std::size_t k = 0; k < n; ++k) stays = stays && (path[k] - plans[i].second.planned_from).norm() < step_m * (1 - 1e-9);
      hovering += stays ? 1 : 0;
    }
    CHECK(sim.summary().stay_fraction == Approx(static_cast<double>(hovering) / static_cast<double>(plans.size())));
    if (planner == "lawnmower") CHECK(sim.summary().stay_fraction < 0.05);  // was 1 when a whole step counted as a hover
  }
}
