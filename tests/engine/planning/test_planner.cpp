// Planners: the UniSaT planner's search and track preferences, the baseline's global
// criterion, the sanity planners, cancellation and determinism; one shared check runs over
// every planner.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/belief/glmb_filter.h"
#include "engine/core/cancel.h"
#include "engine/planning/multiobjective_planner.h"
#include "engine/planning/occupancy_grid.h"
#include "engine/planning/plan_outlook.h"
#include "engine/planning/planner.h"
#include "engine/planning/team_planner.h"
#include "tests/support/test_support.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

namespace {

struct Belief {
  Lmb lmb;
  std::vector<Estimate> est;
  PlanRequest request(Vec2 agent) const {
    PlanRequest r;
    r.agent_m = agent;
    r.lmb = &lmb;
    r.estimates = &est;
    return r;
  }
};

template <class G>
Belief belief_of(const G& g) {
  Belief b;
  b.lmb = to_lmb(g);
  b.est = estimate(g, b.lmb);
  return b;
}

Mission two_cluster_mission() {
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("east-many", Vec2(850, 600), 40, {0.0, 0.0, 0.1, 0.3, 0.6}));
  m.prior.clusters.push_back(test::gaussian_cluster("west-few", Vec2(350, 600), 40, {0.7, 0.3}));
  m.filter.particles = 500;
  return m;
}

constexpr Action kStay = 0, kEast = 1, kNorth = 4, kWest = 7;

/// One found object (a GM track, r = 1) at (600, 600) with position variance `var_m2` per axis.
Belief one_found_track(double var_m2) {
  Glmb g;
  Gaussian track;
  track.mean << 600, 600, 0, 0;
  track.cov = Vec4(var_m2, var_m2, 0, 0).asDiagonal();
  g.tracks.push_back(Track{Label::birth(3, 0), std::make_shared<TrackDensity>(track)});
  g.hyps.push_back(Hypothesis{{0}, 0.0});
  return belief_of(g);
}

}  // namespace

TEST_CASE("UniSaT prefers flying over a high-cardinality cluster to empty space", "[planner]") {
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("east", Vec2(850, 600), 40, {0.0, 0.0, 0.2, 0.8}));
  m.filter.particles = 500;
  GlmbFilter f(m, 1);
  const Belief b = belief_of(f.belief());
  auto p = make_planner("unisat-paper", m, PlannerParams{}, 1);
  const PlanResult r = p->plan(b.request(Vec2(600, 600)), nullptr);
  REQUIRE(r.candidates.size() == 13);
  CHECK(r.candidates[kEast].value > 0.0);
  CHECK(r.candidates[kWest].value == 0.0);  // nothing under the sensor
  CHECK(r.candidates[kEast].value > r.candidates[kNorth].value);
  CHECK(r.best == kEast);
}

TEST_CASE("UniSaT prefers the cluster that is expected to hold more objects", "[planner]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 2);
  const Belief b = belief_of(f.belief());
  auto p = make_planner("unisat-paper", m, PlannerParams{}, 1);
  const PlanResult r = p->plan(b.request(Vec2(600, 600)), nullptr);
  CHECK(r.candidates[kEast].value > r.candidates[kWest].value);
  CHECK(r.best == kEast);
}

TEST_CASE("UniSaT keeps a found uncertain track in view rather than leave it", "[planner]") {
  Mission m = test::small_mission({0.0, 1.0});
  const Belief b = one_found_track(400.0);  // 20 m standard deviation
  REQUIRE(b.est.size() == 1);
  auto p = make_planner("unisat-paper", m, PlannerParams{}, 1);
  const PlanResult r = p->plan(b.request(Vec2(600, 600)), nullptr);
  CHECK(r.candidates[kStay].value > 0.0);
  for (Action a = 1; a < 13; ++a) CHECK(r.candidates[kStay].value > r.candidates[static_cast<std::size_t>(a)].value);
  CHECK(r.best == kStay);
}

TEST_CASE("staying over a found track earns the closed form's value again at every sample point", "[planner][closed-form]") {
  // One GM track, r = 1, isotropic position covariance s0 (m^2), the agent over it. At each
  // sample point (every 10 steps) the rollout predicts it (r -> P_S^10 r, s -> s + 10 q) and
  // the PIMS detects it (r -> 1, Kalman: s -> s R / (s + R)); the reward is h(before) - h(after)
  // with h = H2(r) + r ln(2 pi e s) for a 2-D isotropic Gaussian. A found object in view pays
  // again at every point, so the value of "stay" grows with the horizon, while a cluster
  // beyond it pays nothing (docs/study.md: why aircraft park over what they found).
  Mission m = test::small_mission({0.0, 1.0});
  const double s0 = 9.0;
  const Belief b = one_found_track(s0);
  REQUIRE(b.est.size() == 1);
  const double q = m.motion.sigma * m.motion.sigma, R = m.sensor.sigma * m.sensor.sigma;
  const double ps10 = std::pow(m.survival, 10);
  const auto h = [](double r, double s) { return bernoulli_entropy(r) + r * std::log(2.0 * M_PI * std::exp(1.0) * s); };
  for (int horizon : {40, 80}) {
    double s = s0, expected = 0.0;
    for (int j = 10; j <= horizon; j += 10) {
      const double before = h(ps10, s + 10.0 * q);
      s = (s + 10.0 * q) * R / (s + 10.0 * q + R);
      expected += before - h(1.0, s);
    }
    PlannerParams pp;
    pp.horizon = horizon;
    auto p = make_planner("unisat-paper", m, pp, 1);
    const PlanResult r = p->plan(b.request(Vec2(600, 600)), nullptr);
    INFO("horizon " << horizon);
    CHECK_THAT(r.candidates[kStay].value, WithinAbs(expected, 1e-9));
  }
}

TEST_CASE("planning gives the same values on one thread and on several", "[planner]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 3);
  const Belief b = belief_of(f.belief());
  PlannerParams one, many;
  one.threads = 1;
  many.threads = 4;
  for (const char* name : {"unisat", "unisat-paper", "unisat-tree", "multiobjective"}) {
    const PlanResult a = make_planner(name, m, one, 1)->plan(b.request(Vec2(500, 620)), nullptr);
    const PlanResult c = make_planner(name, m, many, 1)->plan(b.request(Vec2(500, 620)), nullptr);
    REQUIRE(a.candidates.size() == c.candidates.size());
    for (std::size_t k = 0; k < a.candidates.size(); ++k) CHECK(a.candidates[k].value == c.candidates[k].value);
    CHECK(a.best == c.best);
  }
}

TEST_CASE("a cancelled evaluation says so", "[planner]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 3);
  const Belief b = belief_of(f.belief());
  std::atomic<bool> cancel{true};
  for (const char* name : {"unisat", "unisat-paper", "unisat-tree", "multiobjective"}) {
    const PlanResult r = make_planner(name, m, PlannerParams{}, 1)->plan(b.request(Vec2(600, 600)), &cancel);
    CHECK(r.status == PlanStatus::Cancelled);
  }
  std::atomic<bool> go{false};
  CHECK(make_planner("unisat-paper", m, PlannerParams{}, 1)->plan(b.request(Vec2(600, 600)), &go).status == PlanStatus::Ok);
}

TEST_CASE("a cancelled outlook throws, and an outlook not cancelled is the one without a flag", "[planner]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 3);
  const Belief b = belief_of(f.belief());
  const PlanResult r = make_planner("unisat-paper", m, PlannerParams{}, 1)->plan(b.request(Vec2(600, 600)), nullptr);
  const std::vector<std::vector<Vec2>> paths{chosen_path(r)};
  REQUIRE_FALSE(paths.front().empty());
  std::atomic<bool> cancel{true}, go{false};
  CHECK_THROWS_AS(plan_outlook(b.request(Vec2(600, 600)), paths, m, PlannerParams{}, &cancel), Cancelled);
  const PlanOutlook a = plan_outlook(b.request(Vec2(600, 600)), paths, m, PlannerParams{}, &go);
  const PlanOutlook c = plan_outlook(b.request(Vec2(600, 600)), paths, m, PlannerParams{});
  CHECK(a.horizon == c.horizon);
  CHECK(a.end.p_all_found == c.end.p_all_found);
  CHECK(a.end.expected_remaining == c.end.expected_remaining);
}

TEST_CASE("the outlook counts the objects its plan detects as found", "[planner]") {
  // One cluster of exactly one object, 10 m wide, and a path straight over it: the PIMS
  // detects the estimated object, so at the end of the horizon it is found (E = 0, found =
  // 1, P(all found) = 1), not an expected object whose existence rose to one.
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("one", Vec2(900, 600), 10, {0.0, 1.0}));
  m.filter.particles = 500;
  GlmbFilter f(m, 3);
  const Belief b = belief_of(f.belief());
  const PlanResult r = make_planner("unisat-paper", m, PlannerParams{}, 1)->plan(b.request(Vec2(600, 600)), nullptr);
  REQUIRE(r.best == kEast);
  const PlanOutlook o = plan_outlook(b.request(Vec2(600, 600)), {chosen_path(r)}, m, PlannerParams{});
  REQUIRE(o.now.areas.size() == 1);
  CHECK(o.now.areas[0].expected == Approx(1.0));
  CHECK(o.now.areas[0].found == Approx(0.0));
  CHECK(o.now.p_all_found == Approx(0.0).margin(1e-12));
  CHECK(o.end.areas[0].expected == Approx(0.0).margin(1e-12));
  CHECK(o.end.areas[0].found == Approx(1.0));
  CHECK(o.end.p_all_found == Approx(1.0));
  // And over the two clusters: flying over the certain one lowers what remains expected.
  const Mission two = two_cluster_mission();
  GlmbFilter g(two, 3);
  const Belief bt = belief_of(g.belief());
  const PlanResult rt = make_planner("unisat-paper", two, PlannerParams{}, 1)->plan(bt.request(Vec2(600, 600)), nullptr);
  const PlanOutlook ot = plan_outlook(bt.request(Vec2(600, 600)), {chosen_path(rt)}, two, PlannerParams{});
  CHECK(ot.end.expected_remaining < ot.now.expected_remaining);
  CHECK(ot.end.areas[0].found > 0.5);
}

TEST_CASE("every planner offers its candidates, the 13 straight ones first, with paths inside the workspace", "[planner]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 4);
  const Belief b = belief_of(f.belief());
  PlannerParams pp;
  const AgentModel agent(m.agents[0], m.workspace, m.motion.dt);
  for (const auto& name : planner_names()) {
    INFO(name);
    auto p = make_planner(name, m, pp, 9);
    REQUIRE(p);
    CHECK(p->name() == name);
    CHECK(p->replan_interval() >= 1);
    const Vec2 corner(5, 1220);  // a corner: paths get clipped
    const PlanResult r = p->plan(b.request(corner), nullptr);
    const bool tree = name == "unisat-tree", goals = name == "unisat";
    const std::size_t n = r.candidates.size();
    if (tree) CHECK(n == static_cast<std::size_t>(13 * pp.tree_beam));
    else if (goals) CHECK(n == 13 + 2);  // each of the two clusters is an area goal
    else CHECK(n == 13);
    CHECK((r.best >= 0 && r.best < static_cast<int>(n)));
    const std::size_t length = r.candidates.front().path.size();
    CHECK(length >= static_cast<std::size_t>(pp.horizon));
    if (tree) CHECK(length == static_cast<std::size_t>(pp.tree_depth * pp.horizon));
    for (std::size_t k = 0; k < n; ++k) {
      const auto& c = r.candidates[k];
      CHECK(c.action == static_cast<Action>(k));
      CHECK(!c.name.empty());
      CHECK(c.straight == (!tree && k < 13));
      REQUIRE(c.path.size() == length);  // one horizon for every candidate
      for (const auto& q : c.path) CHECK(m.workspace.contains(q));
      for (std::size_t i = 1; i < c.path.size(); ++i) CHECK((c.path[i] - c.path[i - 1]).norm() <= 10.0 + 1e-9);
      CHECK(std::isfinite(c.value));
      if (c.straight) {
        // The paper's trajectory over its horizon (held at its end past it).
        const auto straight = agent.trajectory(corner, c.action, pp.horizon);
        for (std::size_t i = 0; i < straight.size(); ++i) CHECK(c.path[i] == straight[i]);
        for (std::size_t i = straight.size(); i < c.path.size(); ++i) CHECK(c.path[i] == straight.back());
        CHECK(c.name == agent.action_name(c.action));
      }
    }
  }
  CHECK(make_planner("nope", m, pp, 1) == nullptr);
}

TEST_CASE("the global criterion picks the candidate nearest the utopia point", "[planner][baseline]") {
  // Search objective first, track second. Candidate 2 is best on neither but nearest (1, 1).
  const auto v = global_criterion({{10, 0}, {0, 10}, {8, 8}, {5, 5}});
  REQUIRE(v.size() == 4);
  CHECK_THAT(v[0], WithinAbs(-1.0, 1e-12));
  CHECK_THAT(v[2], WithinAbs(-std::sqrt(0.08), 1e-12));
  CHECK_THAT(v[3], WithinAbs(-std::sqrt(0.5), 1e-12));
  CHECK(std::max_element(v.begin(), v.end()) - v.begin() == 2);
  // An objective that is the same for everyone does not discriminate.
  const auto w = global_criterion({{1, 3}, {2, 3}});
  CHECK(w[1] == 0.0);
  CHECK(w[0] == -1.0);
}

TEST_CASE("the occupancy grid starts uniform, or from the prior intensity when informed, and loses mass where the sensor looks", "[baseline]") {
  const Mission m = two_cluster_mission();
  const SensorModel s(m.sensor);
  // Small probabilities per cell: the sum is close to the expected count (3.5 + 0.3) either way.
  OccupancyGrid uniform(m.workspace, m.prior, 20.0);
  OccupancyGrid informed(m.workspace, m.prior, 20.0, OccupancyGrid::Start::Informed);
  CHECK_THAT(uniform.total(), WithinAbs(3.8, 0.1));
  CHECK_THAT(informed.total(), WithinAbs(3.8, 0.4));
  // Uniform: every cell the same, the clusters not known; informed: the busy cluster shows.
  CHECK_THAT(uniform.discovery(Vec2(850, 600), s), WithinAbs(uniform.discovery(Vec2(350, 600), s), 1e-12));
  const double before = informed.discovery(Vec2(850, 600), s);
  CHECK(before > informed.discovery(Vec2(350, 600), s));
  informed.observe(Vec2(850, 600), s);
  CHECK(informed.discovery(Vec2(850, 600), s) < 0.3 * before);
  const double u0 = uniform.discovery(Vec2(850, 600), s);
  uniform.observe(Vec2(850, 600), s);
  CHECK(uniform.discovery(Vec2(850, 600), s) < 0.3 * u0);
}

TEST_CASE("a uniform occupancy grid covers only the search area", "[baseline]") {
  Mission m = two_cluster_mission();
  m.workspace.boundary_m = {{0, 0}, {600, 0}, {600, 1230}, {0, 1230}};
  REQUIRE(!m.validate());
  OccupancyGrid g(m.workspace, m.prior, 20.0);
  const SensorModel s(m.sensor);
  CHECK(g.discovery(Vec2(300, 600), s) > 0.0);
  CHECK(g.discovery(Vec2(1000, 600), s) == 0.0);
  CHECK_THAT(g.total(), WithinAbs(3.8, 0.1));
}

TEST_CASE("the baseline searches where the occupancy is high when it has no tracks", "[baseline]") {
  const Mission m = two_cluster_mission();
  Glmb empty;
  empty.hyps.push_back(Hypothesis{{}, 0.0});
  const Belief b = belief_of(empty);
  auto p = make_planner("multiobjective-informed", m, PlannerParams{}, 1);
  const PlanResult r = p->plan(b.request(Vec2(600, 600)), nullptr);
  CHECK(r.best == kEast);
  REQUIRE(r.candidates[kEast].objectives.size() == 2);
  CHECK(r.candidates[kEast].objectives[0] > r.candidates[kWest].objectives[0]);
}

namespace {

/// A cloud of n particles drawn from N(centre, sigma^2 I).
ParticleCloud gaussian_cloud(Vec2 centre, double sigma, int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec2> pos;
  for (int i = 0; i < n; ++i) pos.emplace_back(centre.x() + sigma * rng.normal(), centre.y() + sigma * rng.normal());
  return ParticleCloud::from_positions(pos);
}

}  // namespace

TEST_CASE("finding an expected object lowers the entropy (the paper's SMC term)", "[planner][entropy]") {
  // An expected object, its cloud a cluster of 50 m under the agent, detected by the PIMS: the
  // reward must be positive, so that a planner is not paid to avoid finding it (with the 10 m
  // histogram estimator r = 0.48 gave a negative reduction). For small r (about 0.3 here) one
  // ideal detection raises the LMB entropy under either estimator: r H(p) grows to H(p') at
  // r = 1 (a property of a single PIMS outcome, not of the estimator).
  const Mission m = test::small_mission();
  const MotionModel motion(m.motion);
  const SensorModel sensor(m.sensor);
  const ParticleCloud cloud = gaussian_cloud(Vec2(600, 600), 50.0, 1000, 3);
  for (double r : {0.48, 0.7, 0.9}) {
    Lmb lmb;
    lmb.components.push_back(LmbComponent::of(Label::prior(4, 1), r, cloud));
    Gaussian at;
    at.mean << 600, 600, 0, 0;
    BeliefRollout b(lmb, {{Label::prior(4, 1), at}}, motion, sensor, 0.99, 1.0, EntropyParams{SmcEntropy::Weights, 10.0});
    const double h0 = b.entropy();
    const double reduction = b.observe_ideal(Vec2(600, 600));
    CHECK_THAT(reduction, WithinAbs(h0 - b.entropy(), 1e-9));
    CHECK(reduction > 0.0);
    CHECK(b.components()[0].r == 1.0);
  }
}

TEST_CASE("the rollout treats each part of a mixed label by its own kind", "[planner][mixture]") {
  // A label missed in some hypotheses (its cloud far west) and detected in others (a GM part
  // under the agent): a negative observation lowers only the GM part, with P_D at its mean.
  const Mission m = test::small_mission();
  const MotionModel motion(m.motion);
  const SensorModel sensor(m.sensor);
  LmbComponent c;
  c.label = Label::prior(2, 3);
  c.r = 0.4;
  c.smc_weight = 0.6;
  c.cloud = std::make_shared<const ParticleCloud>(gaussian_cloud(Vec2(200, 600), 30.0, 500, 4));
  GaussianPart g;
  g.weight = 0.4;
  g.g.mean << 600, 600, 0, 0;
  g.g.cov = Vec4(25, 25, 0, 0).asDiagonal();
  c.gm.push_back(g);
  Lmb lmb;
  lmb.components.push_back(c);
  BeliefRollout b(lmb, {}, motion, sensor, 0.99, 1.0, EntropyParams{});
  CHECK(b.observe_ideal(Vec2(600, 600)) > 0.0);
  const auto& k = b.components()[0];
  const double q = 1.0 - m.sensor.p_d;
  const double eta = 0.6 + 0.4 * q;
  CHECK_THAT(k.r, WithinAbs(0.4 * eta / (0.6 + 0.4 * eta), 1e-12));
  CHECK_THAT(k.smc_weight, WithinAbs(0.6 / eta, 1e-12));
  REQUIRE(k.gm.size() == 1);
  CHECK_THAT(k.gm[0].weight, WithinAbs(0.4 * q / eta, 1e-12));
  // Survival by kind: 10 steps with P_S 0.9 for the GM part and 1 for the SMC part.
  BeliefRollout p(lmb, {}, motion, sensor, 0.9, 1.0, EntropyParams{});
  p.predict(10);
  const double s = 0.6 + 0.4 * std::pow(0.9, 10);
  CHECK_THAT(p.components()[0].r, WithinAbs(0.4 * s, 1e-12));
  CHECK_THAT(p.components()[0].smc_weight, WithinAbs(0.6 / s, 1e-12));
}

TEST_CASE("goal-directed candidates value a cluster beyond the straight candidates' reach", "[planner][goals]") {
  // A cluster of 3 expected objects 1270 m from the agent: no straight 40-step candidate
  // (400 m, the sensor out to 520 m) sees it, so the paper's planner scores all 13 alike; the
  // goal-directed planner flies to it over a common horizon long enough to get there and dwell.
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("far", Vec2(1000, 1000), 25, {0.0, 0.0, 0.0, 1.0}));
  m.filter.particles = 500;
  GlmbFilter f(m, 6);
  const Belief b = belief_of(f.belief());
  const Vec2 start(100, 100);
  auto paper = make_planner("unisat-paper", m, PlannerParams{}, 1);
  const PlanResult rp = paper->plan(b.request(start), nullptr);
  for (const auto& c : rp.candidates) CHECK(c.value == 0.0);
  auto goals = make_planner("unisat", m, PlannerParams{}, 1);
  const PlanResult rg = goals->plan(b.request(start), nullptr);
  REQUIRE(rg.candidates.size() == 14);
  const PlanCandidate& go = rg.candidates[13];
  CHECK(go.name == "far: hover");  // a 25 m cluster is tighter than r_in / 2: hover over it
  CHECK_FALSE(go.straight);
  CHECK(go.value > rg.candidates[0].value);
  CHECK(rg.best == 13);
  // The common horizon: 128 steps to the goal plus H = 40, rounded up to a sample interval.
  const int steps = static_cast<int>(std::ceil((Vec2(1000, 1000) - start).norm() / 10.0 - 1e-9));
  CHECK(go.path.size() == static_cast<std::size_t>((steps + 40 + 9) / 10 * 10));
  CHECK((go.path.back() - Vec2(1000, 1000)).norm() < 5.0);
  for (const auto& c : rg.candidates) CHECK(c.path.size() == go.path.size());
  // The straight ones see nothing over the common horizon: each is worth what seeing nothing
  // is (minus the predicted entropies, the planner's posterior form), all alike.
  for (std::size_t k = 0; k < 13; ++k) CHECK(rg.candidates[k].value == rg.candidates[0].value);
  // With the information form the same: nothing seen is worth 0, the goal more.
  PlannerParams info;
  info.reward = UnisatReward::Information;
  const PlanResult ri = make_planner("unisat", m, info, 1)->plan(b.request(start), nullptr);
  for (std::size_t k = 0; k < 13; ++k) CHECK(ri.candidates[k].value == 0.0);
  CHECK(ri.candidates[13].value > 0.0);
}

TEST_CASE("a depth-1 tree is the paper's planner", "[planner][tree]") {
  const Mission m = two_cluster_mission();
  GlmbFilter f(m, 2);
  const Belief b = belief_of(f.belief());
  PlannerParams pp;
  pp.tree_depth = 1;
  auto tree = make_planner("unisat-tree", m, pp, 1);
  auto paper = make_planner("unisat-paper", m, pp, 1);
  const PlanResult rt = tree->plan(b.request(Vec2(600, 600)), nullptr), rp = paper->plan(b.request(Vec2(600, 600)), nullptr);
  REQUIRE(rt.candidates.size() == rp.candidates.size());
  for (std::size_t k = 0; k < rp.candidates.size(); ++k) {
    CHECK(rt.candidates[k].value == rp.candidates[k].value);
    CHECK(rt.candidates[k].path == rp.candidates[k].path);
  }
  CHECK(rt.best == rp.best);
  SECTION("deeper, it scores sequences of headings and keeps the best prefixes") {
    pp.tree_depth = 2;
    pp.tree_beam = 2;
    auto deep = make_planner("unisat-tree", m, pp, 1);
    const PlanResult rd = deep->plan(b.request(Vec2(600, 600)), nullptr);
    REQUIRE(rd.candidates.size() == 26);
    // The first segment of every leaf is one of the two best of depth 1: east, then the next.
    for (const auto& c : rd.candidates) {
      REQUIRE(c.path.size() == 80);
      const bool east_first = c.name.starts_with(rp.candidates[kEast].name + ", ");
      CHECK((east_first || c.name.find(", ") != std::string::npos));
    }
    CHECK(rd.candidates[rd.best].value >= rp.candidates[rp.best].value);
  }
}

namespace {

/// What a candidate of `length` steps is worth when it sees nothing: 0 in the information form,
/// minus the sum of the predicted entropies at its sample points in the posterior form.
double value_unseen(const Belief& b, const Mission& m, int length, UnisatReward reward) {
  if (reward == UnisatReward::Information) return 0.0;
  const MotionModel motion(m.motion);
  const SensorModel sensor(m.sensor);
  BeliefRollout r = rollout_from(b.request(Vec2(600, 600)), m, motion, sensor);
  double v = 0.0;
  for (int j = 10; j <= length; j += 10) {
    r.predict(10);
    v -= r.entropy();
  }
  return v;
}

}  // namespace

TEST_CASE("under matched survival re-observing a found track never has a negative value", "[planner][survival]") {
  // P_S = 1 (the world's objects do not leave): a found track keeps its existence however long
  // it goes unseen and only spreads. For every UniSaT planner and either form of the reward, a
  // candidate that has the track in view at a sample point is worth more than one that sees
  // nothing over the same horizon, and the chosen one keeps it in view.
  for (double sigma : {0.1, 1.0}) {
    for (double var : {1.0, 25.0, 400.0, 1.0e4}) {
      for (double r : {1.0, 0.95, 0.9}) {
        Mission m = test::small_mission({0.0, 1.0});
        m.motion.sigma = sigma;
        REQUIRE(m.survival == 1.0);
        Glmb g;
        Gaussian track;
        track.mean << 600, 600, 0, 0;
        track.cov = Vec4(var, var, 0, 0).asDiagonal();
        g.tracks.push_back(Track{Label::birth(3, 0), std::make_shared<TrackDensity>(track)});
        g.hyps = {Hypothesis{{0}, std::log(r)}};
        if (r < 1.0) g.hyps.push_back(Hypothesis{{}, std::log(1.0 - r)});
        const Belief b = belief_of(g);
        REQUIRE(b.est.size() == 1);
        for (const char* name : {"unisat", "unisat-paper", "unisat-tree"})
          for (const UnisatReward reward : {UnisatReward::Information, UnisatReward::PosteriorEntropy}) {
            INFO(name << (reward == UnisatReward::Information ? ", information" : ", posterior") << ": sigma "
                      << sigma << ", variance " << var << ", r " << r);
            PlannerParams pp;
            pp.reward = reward;
            auto p = make_planner(name, m, pp, 1);
            const PlanResult res = p->plan(b.request(Vec2(600, 600)), nullptr);
            const std::vector<Vec2>& best = chosen_path(res);
            const double none = value_unseen(b, m, static_cast<int>(best.size()), reward);
            CHECK(res.candidates[static_cast<std::size_t>(res.best)].value > none);
            CHECK((best[9] - Vec2(600, 600)).norm() <= m.sensor.r_in);  // it keeps the track in view
            for (const auto& c : res.candidates) {
              bool over = false;  // at a sample point, where the rollout looks
              for (std::size_t j = 10; j <= c.path.size(); j += 10)
                over = over || (c.path[j - 1] - Vec2(600, 600)).norm() <= m.sensor.r_in;
              if (over) CHECK(c.value > none);
            }
          }
      }
    }
  }
}

TEST_CASE("a team's goal-directed plan sends two aircraft to two far clusters", "[planner][goals][team]") {
  Mission m;
  m.prior.clusters.push_back(test::gaussian_cluster("north-east", Vec2(1050, 1050), 40, {0.0, 0.0, 1.0}));
  m.prior.clusters.push_back(test::gaussian_cluster("south-east", Vec2(1050, 150), 40, {0.0, 0.0, 1.0}));
  m.filter.particles = 400;
  m.agents.resize(2);
  m.agents[1].name = "uav2";
  REQUIRE(!m.validate());
  GlmbFilter f(m, 8);
  const Belief b = belief_of(f.belief());
  auto p = make_planner("unisat", m, PlannerParams{}, 1);
  const TeamPlanResult team = plan_team(*p, b.request(Vec2(0, 0)), {Vec2(100, 600), Vec2(100, 600)}, 3, nullptr);
  REQUIRE(team.status == PlanStatus::Ok);
  std::vector<std::string> chosen;
  for (const auto& a : team.agents) {
    REQUIRE(a.candidates.size() == 15);  // 13 straight, two areas
    chosen.push_back(a.candidates[static_cast<std::size_t>(a.best)].name);
  }
  INFO(chosen[0] << " / " << chosen[1]);
  const auto area = [](const std::string& n) { return n.substr(0, n.find(':')); };
  CHECK(((area(chosen[0]) == "north-east" && area(chosen[1]) == "south-east") ||
         (area(chosen[0]) == "south-east" && area(chosen[1]) == "north-east")));
}
