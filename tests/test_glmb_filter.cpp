// Closed-form checks and invariants of the joint GLMB prediction-update.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "engine/belief/entropy.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/simulation/sensor_simulator.h"
#include "test_support.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

Scan scan_at(int t, Vec2 agent, std::vector<Vec2> z = {}) {
  Scan s;
  s.t = t;
  s.agent_m = agent;
  s.detections_m = std::move(z);
  return s;
}

}  // namespace

TEST_CASE("an empty scan over a fully covered cluster gives rho(n) (1 - P_D)^n", "[filter]") {
  // Every particle lies well inside r_in, so P_D(x) = p_d for the whole cloud.
  Mission m = test::small_mission({0.1, 0.2, 0.3, 0.4}, 5.0);
  m.survival = 1.0;
  m.birth.enabled = false;
  GlmbFilter f(m, 7);
  REQUIRE(f.step(scan_at(0, Vec2(600, 600))) == std::nullopt);
  const auto pmf = f.belief().cardinality();
  const double q = 1.0 - m.sensor.p_d;
  std::vector<double> expect{0.1, 0.2 * q, 0.3 * q * q, 0.4 * q * q * q};
  const double z = sum(expect);
  REQUIRE(pmf.size() == 4);
  for (std::size_t n = 0; n < 4; ++n) CHECK_THAT(pmf[n], WithinAbs(expect[n] / z, 1e-12));
}

TEST_CASE("an empty scan reweights the particles under the sensor by 1 - P_D", "[filter]") {
  // A wide cloud partly under the sensor: particles in view lose weight, the rest gain.
  Mission m = test::small_mission({0.0, 1.0}, 100.0);
  m.survival = 1.0;
  m.birth.enabled = false;
  GlmbFilter f(m, 3);
  const ParticleCloud before = *f.belief().tracks[0].cloud();
  const Vec2 agent(650, 600);
  REQUIRE(f.step(scan_at(0, agent)) == std::nullopt);
  // The single-label hypothesis is the only one (P_S = 1, no birth): its track is the miss.
  REQUIRE(f.belief().hyps.size() == 1);
  const ParticleCloud* after = f.belief().tracks[0].cloud();
  REQUIRE(after != nullptr);
  REQUIRE(after->size() == before.size());
  SensorModel s(m.sensor);
  // log w_i' - log w_i = log(1 - P_D(x_i)) - log <1 - P_D, p> for every particle.
  double miss_mass = 0.0;
  for (std::size_t i = 0; i < before.size(); ++i)
    miss_mass += std::exp(before.log_w[i]) * (1.0 - s.p_d(agent, before.px[i], before.py[i]));
  for (std::size_t i = 0; i < before.size(); i += 37) {
    const double expect = before.log_w[i] + std::log(1.0 - s.p_d(agent, before.px[i], before.py[i])) -
                          std::log(miss_mass);
    CHECK_THAT(after->log_w[i], WithinAbs(expect, 1e-9));
  }
}

TEST_CASE("a single GM track and a detection give exactly the Kalman posterior", "[filter]") {
  Mission m = test::small_mission({0.0, 1.0});
  m.survival = 1.0;
  m.birth.enabled = false;
  Glmb g;
  Gaussian prior;
  prior.mean << 600, 610, 0, 0;
  prior.cov = Vec4(30, 20, 0, 0).asDiagonal();
  prior.cov(0, 1) = prior.cov(1, 0) = 5;
  g.tracks.push_back(Track{Label::prior(0, 1), std::make_shared<TrackDensity>(prior)});
  g.hyps.push_back(Hypothesis{{0}, 0.0});
  GlmbFilter f(m, Glmb(g), 1);
  const Vec2 agent(600, 600), z(603, 606);
  REQUIRE(f.step(scan_at(0, agent, {z})) == std::nullopt);

  // Hand-computed Kalman update with H = [I 0], R = sigma^2 I.
  const Mat2 R = Mat2::Identity() * 25.0;
  const Mat2 S = prior.pos_cov() + R;
  const Eigen::Matrix<double, 4, 2> K = prior.cov.leftCols<2>() * S.inverse();
  const Vec4 mean = prior.mean + K * (z - prior.pos_mean());
  const Mat4 cov = prior.cov - K * prior.cov.topRows<2>();

  const Glmb& post = f.belief();
  REQUIRE(post.hyps.size() == 2);  // detected by z, or missed (P_S = 1: it cannot die)
  const Gaussian* detected = nullptr;
  const Gaussian* missed = nullptr;
  double w_det = 0, w_miss = 0;
  for (const auto& h : post.hyps) {
    REQUIRE(h.tracks.size() == 1);
    const Gaussian* gg = post.tracks[static_cast<std::size_t>(h.tracks[0])].gaussian();
    REQUIRE(gg != nullptr);
    if ((gg->mean - prior.mean).norm() < 1e-12) {
      missed = gg;
      w_miss = std::exp(h.log_w);
    } else {
      detected = gg;
      w_det = std::exp(h.log_w);
    }
  }
  REQUIRE(detected != nullptr);
  REQUIRE(missed != nullptr);
  for (int i = 0; i < 4; ++i) CHECK_THAT(detected->mean(i), WithinAbs(mean(i), 1e-10));
  for (int i = 0; i < 16; ++i) CHECK_THAT(detected->cov.data()[i], WithinAbs(cov.data()[i], 1e-10));
  // Weight ratio: P_D N(z; Hm, S) / kappa  over  1 - P_D.
  const Vec2 e = z - prior.pos_mean();
  const double lik = std::exp(-0.5 * e.dot(S.inverse() * e)) / (2 * std::numbers::pi * std::sqrt(S.determinant()));
  const double kappa = m.sensor.clutter_rate / (std::numbers::pi * m.sensor.r_out * m.sensor.r_out);
  CHECK_THAT(w_det / w_miss, WithinRel(m.sensor.p_d * lik / kappa / (1 - m.sensor.p_d), 1e-9));
  CHECK_THAT(w_det + w_miss, WithinAbs(1.0, 1e-12));
}

TEST_CASE("a zero-step prediction changes nothing", "[filter]") {
  Mission m = test::small_mission({0.3, 0.4, 0.3}, 50.0);
  GlmbFilter f(m, 5);
  const Glmb before = f.belief();
  // An agent far from the cloud: no particle in view, and no time passes.
  REQUIRE(f.step(scan_at(0, Vec2(0, 0))) == std::nullopt);
  const Glmb& after = f.belief();
  REQUIRE(after.hyps.size() == before.hyps.size());
  for (std::size_t i = 0; i < after.hyps.size(); ++i) CHECK_THAT(after.hyps[i].log_w, WithinAbs(before.hyps[i].log_w, 1e-12));
  REQUIRE(after.tracks.size() == before.tracks.size());
  for (std::size_t t = 0; t < after.tracks.size(); ++t) {
    CHECK(after.tracks[t].label == before.tracks[t].label);
    CHECK(after.tracks[t].cloud()->px == before.tracks[t].cloud()->px);
  }
}

TEST_CASE("scans out of order are rejected and leave the belief unchanged", "[filter]") {
  Mission m = test::small_mission();
  GlmbFilter f(m, 5);
  REQUIRE(f.step(scan_at(3, Vec2(600, 600))) == std::nullopt);
  const auto pmf = f.belief().cardinality();
  auto e = f.step(scan_at(3, Vec2(600, 600)));
  REQUIRE(e.has_value());
  CHECK(e->field == "/t");
  CHECK(f.step(scan_at(2, Vec2(600, 600))).has_value());
  CHECK(f.belief().cardinality() == pmf);
  CHECK(f.belief().t == 3);
}

namespace {

/// A scripted scene: three objects near (600, 600) of which the prior expects at most two
/// (the third must enter by birth), the agent flying in from the side and then circling
/// over them, a sensor with a lot of clutter (0.5 false detections per scan).
struct SceneRun {
  std::vector<Vec2> truth;
  std::vector<std::vector<double>> pmfs;
  std::vector<double> hyp_weight_sums;
  std::vector<double> entropies;
};

Mission scene_mission() {
  Mission m = test::small_mission({0.2, 0.4, 0.4}, 40.0);
  m.sensor.clutter_rate = 0.5;
  m.filter.particles = 1000;
  return m;
}

SceneRun run_scene(GlmbFilter& f, int scans, std::uint64_t truth_seed) {
  SceneRun out;
  out.truth = {{590, 585}, {630, 610}, {570, 640}};
  Rng rng(truth_seed);
  SensorModel sensor(f.mission().sensor);
  for (int t = 0; t < scans; ++t) {
    for (auto& x : out.truth) x += Vec2(rng.normal(), rng.normal());  // random walk, 1 m/step
    const double a = 0.2 * t;
    const Vec2 agent = t < 10 ? Vec2(400 + 20.0 * t, 600) : Vec2(600 + 15 * std::cos(a), 610 + 15 * std::sin(a));
    const SimulatedScan s = simulate_scan(t, agent, out.truth, sensor, rng);
    REQUIRE(f.step(s.scan) == std::nullopt);
    out.pmfs.push_back(f.belief().cardinality());
    out.hyp_weight_sums.push_back(f.belief().total_weight());
    const Lmb lmb = to_lmb(f.belief());
    out.entropies.push_back(lmb_entropy(lmb, f.mission().filter.entropy_cell_m));
  }
  return out;
}

}  // namespace

TEST_CASE("a 50-scan run with clutter finds and keeps the objects of a scripted scene", "[filter][scene]") {
  GlmbFilter f(scene_mission(), 11);
  const SceneRun run = run_scene(f, 50, 99);
  const Glmb& g = f.belief();
  const Lmb lmb = to_lmb(g);
  const auto est = estimate(g, lmb);
  CHECK(map_cardinality(g.cardinality()) == 3);
  REQUIRE(est.size() == 3);
  for (const Vec2& x : run.truth) {
    double best = 1e9;
    for (const auto& e : est) {
      best = std::min(best, (e.moments.pos_mean() - x).norm());
    }
    CHECK(best < 10.0);
  }
  for (const auto& e : est) CHECK(e.kind == TrackKind::Gm);
  // The expected number of objects (the sum of the LMB existences) is close to 3.
  double r_sum = 0.0;
  for (const auto& comp : lmb.components) r_sum += comp.r;
  CHECK(r_sum > 2.8);
  CHECK(r_sum < 3.3);
}

TEST_CASE("weights and cardinality pmfs sum to one after every step", "[filter][scene]") {
  GlmbFilter f(scene_mission(), 4);
  const SceneRun run = run_scene(f, 30, 5);
  for (std::size_t k = 0; k < run.pmfs.size(); ++k) {
    CHECK_THAT(sum(run.pmfs[k]), WithinAbs(1.0, 1e-9));
    CHECK_THAT(run.hyp_weight_sums[k], WithinAbs(1.0, 1e-9));
    CHECK(std::isfinite(run.entropies[k]));
  }
  for (const auto& tr : f.belief().tracks) {
    if (const auto* c = tr.cloud()) {
      double s = 0.0;
      for (double lw : c->log_w) s += std::exp(lw);
      CHECK_THAT(s, WithinAbs(1.0, 1e-9));
    }
  }
  CHECK(static_cast<int>(f.belief().hyps.size()) <= f.mission().filter.max_hypotheses);
}

TEST_CASE("the same seed gives the same output bit for bit", "[filter][scene]") {
  GlmbFilter a(scene_mission(), 21), b(scene_mission(), 21), c(scene_mission(), 22);
  const SceneRun ra = run_scene(a, 25, 8), rb = run_scene(b, 25, 8), rc = run_scene(c, 25, 8);
  CHECK(ra.pmfs == rb.pmfs);
  CHECK(ra.entropies == rb.entropies);
  CHECK(a.belief().hyps.size() == b.belief().hyps.size());
  for (std::size_t i = 0; i < a.belief().hyps.size(); ++i) {
    CHECK(a.belief().hyps[i].log_w == b.belief().hyps[i].log_w);
    CHECK(a.belief().hyps[i].tracks == b.belief().hyps[i].tracks);
  }
  CHECK(ra.entropies != rc.entropies);  // another seed, other particles
}

TEST_CASE("Murty and Gibbs association agree on the scene's cardinality", "[filter][scene]") {
  Mission mm = scene_mission();
  mm.filter.association = AssociationMethod::Murty;
  mm.filter.max_hypotheses = 200;
  GlmbFilter murty(mm, 11);
  run_scene(murty, 40, 99);
  Mission mg = scene_mission();
  mg.filter.max_hypotheses = 200;
  GlmbFilter gibbs(mg, 11);
  run_scene(gibbs, 40, 99);
  CHECK(map_cardinality(murty.belief().cardinality()) == map_cardinality(gibbs.belief().cardinality()));
  CHECK(estimate(murty.belief(), to_lmb(murty.belief())).size() == 3);
}

TEST_CASE("expected objects keep their existence over time, found ones decay by P_S", "[filter]") {
  // One SMC label (prior) and one GM label (found), the sensor far from both.
  Mission m = test::small_mission({0.0, 1.0}, 20.0);
  m.survival = 0.9;
  m.prior_survival = 1.0;
  m.birth.enabled = false;
  GlmbFilter init(m, 2);
  Glmb g = init.belief();
  Gaussian found;
  found.mean << 900, 900, 0, 0;
  found.cov = Vec4(25, 25, 0, 0).asDiagonal();
  g.tracks.push_back(Track{Label::birth(0, 0), std::make_shared<TrackDensity>(found)});
  g.hyps = {Hypothesis{{0, 1}, 0.0}};
  GlmbFilter f(m, std::move(g), 3);
  REQUIRE(f.step(scan_at(5, Vec2(100, 100))) == std::nullopt);
  const Lmb lmb = to_lmb(f.belief());
  REQUIRE(lmb.components.size() == 2);
  for (const auto& c : lmb.components) {
    if (c.kind() == TrackKind::Smc) {
      CHECK_THAT(c.r, WithinAbs(1.0, 1e-12));
    } else {
      CHECK_THAT(c.r, WithinAbs(std::pow(0.9, 5), 1e-9));
    }
  }
}

TEST_CASE("every prior kind and the near-constant-velocity model run through the filter", "[filter]") {
  Mission m;
  m.motion.model = MotionKind::NearConstantVelocity;
  m.motion.sigma = 0.5;
  m.filter.particles = 300;
  Cluster poly;
  poly.spatial = UniformPolygonSpatial{{{500, 500}, {700, 500}, {700, 650}, {500, 650}}};
  poly.cardinality = {0.5, 0.5};
  Cluster grid;
  grid.spatial = GridSpatial{Vec2(100, 100), 20.0, {{1, 2, 1}, {0, 3, 0}}};
  grid.cardinality = {0.3, 0.7};
  auto mix = std::make_shared<MixtureSpatial>();
  mix->components.push_back({0.5, GaussianSpatial{Vec2(900, 900), Mat2::Identity() * 400}});
  mix->components.push_back({0.5, poly.spatial});
  Cluster mixture;
  mixture.spatial = mix;
  mixture.cardinality = {0.2, 0.3, 0.5};
  m.prior.clusters = {poly, grid, mixture};
  REQUIRE(!m.validate());
  GlmbFilter f(m, 8);
  Rng rng(1);
  SensorModel sensor(m.sensor);
  std::vector<Vec2> truth{{600, 560}, {130, 110}};
  for (int t = 0; t < 20; ++t) {
    const Vec2 agent(560 + 5.0 * t, 560);
    REQUIRE(f.step(simulate_scan(t, agent, truth, sensor, rng).scan) == std::nullopt);
    CHECK_THAT(f.belief().total_weight(), WithinAbs(1.0, 1e-9));
  }
  const Lmb lmb = to_lmb(f.belief());
  CHECK(std::isfinite(lmb_entropy(lmb, m.filter.entropy_cell_m)));
  // The object under the sensor has been found.
  bool found = false;
  for (const auto& c : lmb.components)
    found = found || (c.kind() == TrackKind::Gm && c.r > 0.5 && (c.moments().pos_mean() - truth[0]).norm() < 15.0);
  CHECK(found);
}
