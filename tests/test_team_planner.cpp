// The team's plan (engine/planning/team_planner.h): sequential greedy over the agents with the
// team's rollout, so two aircraft at one start split over two clusters instead of flying to the
// same one; the rounds end; a team of one is the planner's own plan; planners that ignore the
// team plan each agent once.
#include <catch2/catch.hpp>

#include <atomic>

#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/planning/team_planner.h"
#include "test_support.h"

using namespace unisat;

namespace {

constexpr Action kEast = 1, kWest = 7;

/// Two clusters 250 m either side of the start, the east one a little more likely to hold
/// objects: one aircraft alone flies east.
Mission two_cluster_team(int agents) {
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("east", Vec2(850, 600), 30, {0.0, 0.1, 0.2, 0.7}));
  m.prior.clusters.push_back(test::gaussian_cluster("west", Vec2(350, 600), 30, {0.0, 0.2, 0.2, 0.6}));
  m.filter.particles = 400;
  m.agents.resize(static_cast<std::size_t>(agents));
  for (int i = 0; i < agents; ++i) m.agents[static_cast<std::size_t>(i)].name = "uav" + std::to_string(i + 1);
  REQUIRE(!m.validate());
  return m;
}

struct Belief {
  Lmb lmb;
  std::vector<Estimate> est;
  PlanRequest request() const {
    PlanRequest r;
    r.lmb = &lmb;
    r.estimates = &est;
    return r;
  }
};

Belief belief_of(const Mission& m) {
  GlmbFilter f(m, 3);
  Belief b;
  b.lmb = to_lmb(f.belief());
  b.est = estimate(f.belief(), b.lmb);
  return b;
}

/// Counts the plans asked of a planner.
class Counting : public Planner {
 public:
  explicit Counting(std::unique_ptr<Planner> p) : p_(std::move(p)) {}
  std::string name() const override { return p_->name(); }
  int replan_interval() const override { return p_->replan_interval(); }
  bool cooperative() const override { return p_->cooperative(); }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override {
    ++calls;
    return p_->plan(req, cancel);
  }
  int calls = 0;

 private:
  std::unique_ptr<Planner> p_;
};

}  // namespace

TEST_CASE("a team of one's plan is the planner's own plan", "[team]") {
  const Mission m = two_cluster_team(1);
  const Belief b = belief_of(m);
  for (const auto& name : planner_names()) {
    INFO(name);
    auto a = make_planner(name, m, PlannerParams{}, 5), c = make_planner(name, m, PlannerParams{}, 5);
    PlanRequest req = b.request();
    req.agent_m = Vec2(600, 600);
    const PlanResult alone = a->plan(req, nullptr);
    const TeamPlanResult team = plan_team(*c, b.request(), {Vec2(600, 600)}, 3, nullptr);
    REQUIRE(team.agents.size() == 1);
    CHECK(team.rounds == 1);
    CHECK(team.agents[0].best == alone.best);
    REQUIRE(team.agents[0].candidates.size() == alone.candidates.size());
    for (std::size_t k = 0; k < alone.candidates.size(); ++k)
      CHECK(team.agents[0].candidates[k].value == alone.candidates[k].value);
  }
}

TEST_CASE("two aircraft at one start split over the two clusters instead of searching the same one", "[team]") {
  const Mission m = two_cluster_team(2);
  const Belief b = belief_of(m);
  for (const char* name : {"unisat", "multiobjective-informed"}) {
    INFO(name);
    // Alone, an aircraft flies to the east cluster.
    auto solo = make_planner(name, two_cluster_team(1), PlannerParams{}, 5);
    PlanRequest req = b.request();
    req.agent_m = Vec2(600, 600);
    CHECK(solo->plan(req, nullptr).best == kEast);
    Counting p(make_planner(name, m, PlannerParams{}, 5));
    const TeamPlanResult team = plan_team(p, b.request(), {Vec2(600, 600), Vec2(600, 600)}, 3, nullptr);
    REQUIRE(team.status == PlanStatus::Ok);
    REQUIRE(team.agents.size() == 2);
    CHECK(team.agents[0].best == kEast);
    CHECK(team.agents[1].best == kWest);
    // Round 1 plans both; round 2 plans agent 0 again (agent 1's choice is new to it), not agent
    // 1 (nothing changed for it), changes nothing and ends the plan: 2 rounds, 3 plans.
    CHECK(team.rounds == 2);
    CHECK(p.calls == 3);
  }
}

TEST_CASE("the team's rollout counts what the team learns once", "[team]") {
  // Agent 1's candidates with agent 0 flying east: following it east is worth less than alone
  // (agent 0 learns most of it), west is worth as much as alone (nothing of agent 0's there).
  const Mission m = two_cluster_team(2);
  const Belief b = belief_of(m);
  auto p = make_planner("unisat", m, PlannerParams{}, 5);
  PlanRequest lead = b.request();
  lead.agent_m = Vec2(600, 600);
  const PlanResult first = p->plan(lead, nullptr);
  PlanRequest alone = b.request();
  alone.agent = 1;
  alone.agent_m = Vec2(600, 600);
  const PlanResult solo = p->plan(alone, nullptr);
  PlanRequest with = alone;
  with.team = {TeamPath{0, &chosen_path(first)}};
  const PlanResult joint = p->plan(with, nullptr);
  // The joint values count agent 0's information too: subtract what agent 0 alone gathers.
  const double lead_value = first.candidates[kEast].value;
  CHECK(joint.candidates[kEast].value - lead_value < 0.5 * solo.candidates[kEast].value);
  CHECK(joint.candidates[kWest].value - lead_value == Approx(solo.candidates[kWest].value).epsilon(0.05));
}

TEST_CASE("planners that ignore the team plan each agent once, and the rounds are bounded", "[team]") {
  const Mission m = two_cluster_team(3);
  const Belief b = belief_of(m);
  for (const char* name : {"random", "lawnmower"}) {
    INFO(name);
    Counting p(make_planner(name, m, PlannerParams{}, 5));
    const TeamPlanResult team = plan_team(p, b.request(), {Vec2(600, 600), Vec2(500, 500), Vec2(700, 700)}, 5, nullptr);
    CHECK(team.rounds == 1);
    CHECK(p.calls == 3);
  }
  for (int bound : {1, 2}) {
    Counting p(make_planner("unisat", m, PlannerParams{}, 5));
    const TeamPlanResult team = plan_team(p, b.request(), {Vec2(600, 600), Vec2(600, 600), Vec2(600, 600)}, bound, nullptr);
    CHECK(team.rounds <= bound);
    CHECK(p.calls >= 3);
    CHECK(p.calls <= 3 * team.rounds);
  }
}

TEST_CASE("a cancelled team plan says so", "[team]") {
  const Mission m = two_cluster_team(2);
  const Belief b = belief_of(m);
  auto p = make_planner("unisat", m, PlannerParams{}, 5);
  std::atomic<bool> cancel{true};
  CHECK(plan_team(*p, b.request(), {Vec2(600, 600), Vec2(600, 600)}, 3, &cancel).status == PlanStatus::Cancelled);
}
