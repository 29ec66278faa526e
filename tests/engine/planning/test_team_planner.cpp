// The team's plan (engine/planning/team_planner.h): sequential greedy over the agents with the
// team's rollout, so two aircraft at one start split over two clusters instead of flying to the
// same one; the rounds end; a team of one is the planner's own plan; planners that ignore the
// team plan each agent once.
#include <catch2/catch.hpp>

#include <atomic>

#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/loop/mission_engine.h"
#include "engine/models/agent_model.h"
#include "engine/planning/coverage_path.h"
#include "engine/planning/team_planner.h"
#include "tests/support/test_support.h"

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
  for (const char* name : {"unisat-paper", "multiobjective-informed"}) {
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
  auto p = make_planner("unisat-paper", m, PlannerParams{}, 5);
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
    Counting p(make_planner("unisat-paper", m, PlannerParams{}, 5));
    const TeamPlanResult team = plan_team(p, b.request(), {Vec2(600, 600), Vec2(600, 600), Vec2(600, 600)}, bound, nullptr);
    CHECK(team.rounds <= bound);
    CHECK(p.calls >= 3);
    CHECK(p.calls <= 3 * team.rounds);
  }
}

namespace {

/// One object certain at (600, 600), found by three scans over it and then unseen for `gap`
/// steps (the scans from far away: its existence falls by P_S per step, its covariance grows
/// by the random walk of `sigma` m a step). Aircraft "near" 30 m from it and "far" 220 m (beyond
/// r_out at the first sample point) plan as a team with `planner`, in both orders; true when,
/// both times, the near one's chosen path keeps the object within r_in at every sample point.
bool nearest_keeps_found_object(int gap, double survival = 1.0, double sigma = 0.1,
                                const std::string& planner = "unisat-paper") {
  Mission m;
  m.survival = m.prior_survival = survival;
  m.motion.sigma = sigma;
  m.prior.clusters.push_back(test::gaussian_cluster("found", Vec2(600, 600), 10, {0.0, 1.0}));
  m.filter.particles = 400;
  m.agents.resize(2);
  m.agents[0].name = "near";
  m.agents[1].name = "far";
  REQUIRE(!m.validate());
  GlmbFilter f(m, 3);
  for (int t = 0; t < 3 + gap; ++t) {
    Scan sc;
    sc.t = t;
    sc.agent_m = t < 3 ? Vec2(600, 600) : Vec2(100, 100);
    if (t < 3) sc.detections_m = {Vec2(600.5, 599.5)};
    REQUIRE(!f.step(sc));
  }
  Belief b;
  b.lmb = to_lmb(f.belief());
  b.est = estimate(f.belief(), b.lmb);
  bool found = false;
  for (const auto& e : b.est) found = found || (e.kind == TrackKind::Gm && (e.moments.pos_mean() - Vec2(600, 600)).norm() < 5.0);
  REQUIRE(found);
  bool kept = true;
  for (bool swapped : {false, true}) {
    const Vec2 near_at(630, 600), far_at(820, 600);
    const std::vector<Vec2> at = swapped ? std::vector<Vec2>{far_at, near_at} : std::vector<Vec2>{near_at, far_at};
    auto p = make_planner(planner, m, PlannerParams{}, 5);
    const TeamPlanResult team = plan_team(*p, b.request(), at, 3, nullptr);
    REQUIRE(team.status == PlanStatus::Ok);
    const auto& keep = chosen_path(team.agents[swapped ? 1 : 0]);
    REQUIRE(keep.size() >= 40);
    for (int j = 10; j <= 40; j += 10) {
      const double d = (keep[static_cast<std::size_t>(j - 1)] - Vec2(600, 600)).norm();
      if (d > m.sensor.r_in) {
        UNSCOPED_INFO(planner << ", P_S " << survival << ", sigma " << sigma << ", gap " << gap
                              << (swapped ? ", far aircraft first" : ", near aircraft first") << ", sample point " << j
                              << ": " << d << " m from the object");
        kept = false;
      }
    }
  }
  return kept;
}

}  // namespace

TEST_CASE("a found object is kept in view by the aircraft nearest it, in either order of the team", "[team]") {
  // The world's objects do not leave and the model says so (P_S = 1): fresh, and unseen for
  // 10, 30, 60 and 300 steps, drifting (0.1 m a step) or walking (1 m a step), the near
  // aircraft keeps it in view, with the paper's candidates and the goal-directed ones.
  for (const char* planner : {"unisat-paper", "unisat"})
    for (double sigma : {0.1, 1.0})
      for (int gap : {0, 10, 30, 60, 300}) CHECK(nearest_keeps_found_object(gap, 1.0, sigma, planner));
}

// What issue 23 kept as a failing case, and why it went: with P_S = 0.99 for objects that never
// died (the model disagreeing with the world), a track unseen for 60 steps had existence 0.55
// and covariance 68 m^2; the PIMS detects it (it is in the estimate) and sets r to 1, and by
// eq. 7 h = H_b(r) + r H(p) rose (0.69 + 0.50 x 7.2 = 4.3 to 5.8 nats), so staying over it was
// worth -0.25 and the near aircraft left a lost track it could re-acquire. Under matched
// survival the track keeps r = 1 (above, and the planner's "never a negative value" case), so
// the re-acquisition holds. In a world whose objects do leave (P_S < 1 in world and model alike)
// the PIMS still prices a long-unseen, likely gone track this way: shown here, not a defect of
// the matched built-ins (README, "What is not done").
TEST_CASE("in a world whose objects leave, a long-unseen track is left (the PIMS prices r -> 1)", "[team][survival]") {
  CHECK(nearest_keeps_found_object(30, 0.99, 1.0));
  CHECK_FALSE(nearest_keeps_found_object(60, 0.99, 1.0));
}

TEST_CASE("a silent aircraft is planned against the others, but no other counts on its path", "[team][silent]") {
  const Mission m = two_cluster_team(2);
  const Belief b = belief_of(m);
  auto solo = make_planner("unisat-paper", two_cluster_team(1), PlannerParams{}, 5);
  PlanRequest req = b.request();
  req.agent_m = Vec2(600, 600);
  const PlanResult alone = solo->plan(req, nullptr);
  REQUIRE(alone.best == kEast);
  for (int silent : {1, 0}) {
    INFO("silent agent " << silent);
    const int lead = 1 - silent;
    std::vector<bool> counted(2, true);
    counted[static_cast<std::size_t>(silent)] = false;
    auto p = make_planner("unisat-paper", m, PlannerParams{}, 5);
    const TeamPlanResult team = plan_team(*p, b.request(), {Vec2(600, 600), Vec2(600, 600)}, 3, nullptr, counted);
    REQUIRE(team.status == PlanStatus::Ok);
    // The counted aircraft plans as if alone: the silent one's path is not in its rollout.
    const PlanResult& l = team.agents[static_cast<std::size_t>(lead)];
    CHECK(l.best == kEast);
    REQUIRE(l.candidates.size() == alone.candidates.size());
    for (std::size_t k = 0; k < alone.candidates.size(); ++k) CHECK(l.candidates[k].value == alone.candidates[k].value);
    // The silent one is planned with the counted one's east path flown alongside: west.
    CHECK(team.agents[static_cast<std::size_t>(silent)].best == kWest);
  }
}

TEST_CASE("the mission engine stops counting on an aircraft that sent no scan for a replanning interval", "[team][silent]") {
  Mission m = two_cluster_team(2);
  m.agents[0].start_m = m.agents[1].start_m = Vec2(600, 600);
  MissionEngine engine(m, "unisat-paper", PlannerParams{}, 4);
  const auto scan = [](int agent, int t) { return test::agent_scan(agent, t, Vec2(600, 600)); };
  EngineStep out;
  // Both scan up to t = 9, then only uav1: at t = 10 uav2's last scan (9) is in the interval.
  for (int t = 0; t <= 20; ++t) {
    TeamScan ts{t, {scan(0, t)}};
    if (t <= 9) ts.scans.push_back(scan(1, t));
    REQUIRE(engine.step(ts, out) == std::nullopt);
    if (t == 0 || t == 10) {
      REQUIRE(out.replanned);
      CHECK_FALSE(out.agents[1].silent);
      CHECK(out.agents[0].plan.best != out.agents[1].plan.best);  // they split
    }
  }
  // At t = 20 uav2 has been silent since t = 9: uav1 plans as if alone on the same belief.
  REQUIRE(out.replanned);
  CHECK_FALSE(out.agents[0].silent);
  CHECK(out.agents[1].silent);
  CHECK(out.agents[1].last_scan_t == 9);
  auto alone = make_planner("unisat-paper", m, PlannerParams{}, 4);
  PlanRequest req;
  req.t = 20;
  req.lmb = &out.lmb;
  req.estimates = &out.estimates;
  req.agent_m = out.agents[0].agent_m;
  const PlanResult own = alone->plan(req, nullptr);
  REQUIRE(own.candidates.size() == out.agents[0].plan.candidates.size());
  for (std::size_t k = 0; k < own.candidates.size(); ++k)
    CHECK(out.agents[0].plan.candidates[k].value == own.candidates[k].value);
  REQUIRE(out.outlook.has_value());
  // Its first scan again makes it counted at the next plan.
  for (int t = 21; t <= 30; ++t) REQUIRE(engine.step(TeamScan{t, {scan(0, t), scan(1, t)}}, out) == std::nullopt);
  REQUIRE(out.replanned);
  CHECK_FALSE(out.agents[1].silent);
  CHECK(out.agents[1].last_scan_t == 30);
}

TEST_CASE("a pose moves an aircraft without a filter update, and a lost link makes it silent at the next plan", "[team][silent][pose]") {
  Mission m = two_cluster_team(2);
  m.agents[0].start_m = m.agents[1].start_m = Vec2(600, 600);
  const auto scan = [](int agent, int t) { return test::agent_scan(agent, t, Vec2(600, 600)); };
  MissionEngine with_pose(m, "unisat", PlannerParams{}, 4);
  MissionEngine without(m, "unisat", PlannerParams{}, 4);
  EngineStep a, b;
  for (int t = 0; t < 5; ++t) {
    REQUIRE(with_pose.step(TeamScan{t, {scan(0, t), scan(1, t)}}, a) == std::nullopt);
    REQUIRE(without.step(TeamScan{t, {scan(0, t), scan(1, t)}}, b) == std::nullopt);
  }
  // t = 5: uav2 does not scan; its autopilot says it is at (900, 300).
  TeamScan posed{5, {scan(0, 5)}};
  posed.poses.push_back(AgentPose{1, Vec2(900, 300)});
  REQUIRE(with_pose.step(posed, a) == std::nullopt);
  REQUIRE(without.step(TeamScan{5, {scan(0, 5)}}, b) == std::nullopt);
  CHECK(a.agents[1].agent_m == Vec2(900, 300));
  CHECK(b.agents[1].agent_m == Vec2(600, 600));  // its last scan's
  CHECK_FALSE(a.agents[1].scanned);
  CHECK(a.agents[1].last_scan_t == 4);
  // No filter update from the pose: the belief is the one without it, bit for bit.
  CHECK(a.cardinality == b.cardinality);
  CHECK(a.entropy == b.entropy);
  REQUIRE(a.lmb.components.size() == b.lmb.components.size());
  for (std::size_t k = 0; k < a.lmb.components.size(); ++k) CHECK(a.lmb.components[k].r == b.lmb.components[k].r);
  // Its link lost from t = 6 on, while it still scans: silent at the plan of t = 10 only.
  for (int t = 6; t <= 10; ++t) {
    TeamScan ts{t, {scan(0, t), scan(1, t)}};
    ts.link_lost = {1};
    REQUIRE(with_pose.step(ts, a) == std::nullopt);
  }
  REQUIRE(a.replanned);
  CHECK_FALSE(a.agents[0].silent);
  CHECK(a.agents[1].silent);
  CHECK(a.agents[1].last_scan_t == 10);
  for (int t = 11; t <= 20; ++t) REQUIRE(with_pose.step(TeamScan{t, {scan(0, t), scan(1, t)}}, a) == std::nullopt);
  CHECK_FALSE(a.agents[1].silent);
  // What is refused: a pose of an aircraft that scans, twice, or of none of the team; a lost
  // link of none of it.
  TeamScan bad{21, {scan(0, 21)}};
  bad.poses = {AgentPose{0, Vec2(1, 1)}};
  CHECK(with_pose.step(bad, a)->field == "/poses/0/agent");
  bad.poses = {AgentPose{1, Vec2(1, 1)}, AgentPose{1, Vec2(2, 2)}};
  CHECK(with_pose.step(bad, a)->field == "/poses/1/agent");
  bad.poses = {AgentPose{2, Vec2(1, 1)}};
  CHECK(with_pose.step(bad, a)->field == "/poses/0/agent");
  bad.poses = {};
  bad.link_lost = {5};
  CHECK(with_pose.step(bad, a)->field == "/link_lost/0");
}

TEST_CASE("a lawnmower team splits the lanes again over the aircraft still scanning", "[team][silent]") {
  // 8 lanes 160 m apart: uav1 sweeps lanes 0-3 (y <= 560), uav2 lanes 4-7 (y >= 720). uav2
  // falls silent after t = 9: from the plan where it counts as silent, uav1 sweeps all eight
  // lanes; uav2 back from t = 700: the lanes are split in two again.
  Mission m = two_cluster_team(2);
  m.agents[0].start_m = m.agents[1].start_m = Vec2(600, 600);
  REQUIRE(lawnmower_lanes(m.workspace, 2.0 * m.sensor.r_in) == 8);
  const std::vector<AgentModel> models = agent_models(m);
  const auto fly = [&](bool goes_silent) {
    MissionEngine engine(m, "lawnmower", PlannerParams{}, 2);
    std::vector<Vec2> at{m.agents[0].start_m, m.agents[1].start_m};
    std::vector<std::vector<Vec2>> track(2);
    EngineStep out;
    for (int t = 0; t < 900; ++t) {
      const bool uav2 = !goes_silent || t <= 9 || t >= 700;
      TeamScan ts{t, {}};
      for (int i = 0; i < (uav2 ? 2 : 1); ++i) ts.scans.push_back(test::agent_scan(i, t, at[static_cast<std::size_t>(i)]));
      REQUIRE(engine.step(ts, out) == std::nullopt);
      for (int i = 0; i < 2; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        track[ui].push_back(at[ui]);
        if (i == 0 || uav2) at[ui] = models[ui].step(at[ui], out.agents[ui].action);
      }
      if (goes_silent && t == 30) CHECK(out.agents[1].silent);
    }
    return track;
  };
  const auto max_y = [](const std::vector<Vec2>& tr, int from, int to) {
    double y = -1.0;
    for (int t = from; t < to; ++t) y = std::max(y, tr[static_cast<std::size_t>(t)].y());
    return y;
  };
  const auto min_y = [](const std::vector<Vec2>& tr, int from, int to) {
    double y = 1e9;
    for (int t = from; t < to; ++t) y = std::min(y, tr[static_cast<std::size_t>(t)].y());
    return y;
  };
  const auto both = fly(false);
  CHECK(max_y(both[0], 20, 900) <= 570.0);
  CHECK(min_y(both[1], 20, 900) >= 710.0);
  const auto alone = fly(true);
  CHECK(max_y(alone[0], 20, 700) >= 1190.0);  // uav1 reached the top lane of uav2's band
  CHECK(max_y(alone[0], 800, 900) <= 570.0);  // and went back to its own once uav2 was back
  CHECK(min_y(alone[1], 800, 900) >= 710.0);
}

TEST_CASE("a cancelled team plan says so", "[team]") {
  const Mission m = two_cluster_team(2);
  const Belief b = belief_of(m);
  auto p = make_planner("unisat-paper", m, PlannerParams{}, 5);
  std::atomic<bool> cancel{true};
  CHECK(plan_team(*p, b.request(), {Vec2(600, 600), Vec2(600, 600)}, 3, &cancel).status == PlanStatus::Cancelled);
}
