// Closed-form checks and invariants of the joint GLMB prediction-update.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <string>

#include "engine/belief/entropy.h"
#include "engine/belief/estimator.h"
#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/core/cancel.h"
#include "engine/simulation/sensor_simulator.h"
#include "tests/support/test_support.h"

using namespace unisat;
using unisat::test::scan_at;
using unisat::test::agent_scan;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

/// The belief's only factor (tests whose belief is one cluster).
const Glmb& only_factor(const FactoredGlmb& b) {
  REQUIRE(b.factors.size() == 1);
  return b.factors.front();
}

/// The product of the factors' total weights (1 when every factor is normalised).
double total_weight(const FactoredGlmb& b) {
  double w = 1.0;
  for (const auto& f : b.factors) w *= f.total_weight();
  return w;
}

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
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
  const ParticleCloud before = *only_factor(f.belief()).tracks[0].cloud();
  const Vec2 agent(650, 600);
  REQUIRE(f.step(scan_at(0, agent)) == std::nullopt);
  // The single-label hypothesis is the only one (P_S = 1, no birth): its track is the miss.
  REQUIRE(only_factor(f.belief()).hyps.size() == 1);
  const ParticleCloud* after = only_factor(f.belief()).tracks[0].cloud();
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

  const Glmb& post = only_factor(f.belief());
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
  const Glmb before = only_factor(f.belief());
  // An agent far from the cloud: no particle in view, and no time passes.
  REQUIRE(f.step(scan_at(0, Vec2(0, 0))) == std::nullopt);
  const Glmb& after = only_factor(f.belief());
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
    out.hyp_weight_sums.push_back(total_weight(f.belief()));
    const Lmb lmb = to_lmb(f.belief());
    out.entropies.push_back(lmb_entropy(lmb, EntropyParams::of(f.mission().filter)));
  }
  return out;
}

/// The two beliefs hold the same factors with the same hypotheses, bit for bit.
void check_same_hypotheses(const FactoredGlmb& a, const FactoredGlmb& b) {
  REQUIRE(a.factors.size() == b.factors.size());
  for (std::size_t k = 0; k < a.factors.size(); ++k) {
    const Glmb &fa = a.factors[k], &fb = b.factors[k];
    REQUIRE(fa.hyps.size() == fb.hyps.size());
    for (std::size_t i = 0; i < fa.hyps.size(); ++i) {
      CHECK(fa.hyps[i].log_w == fb.hyps[i].log_w);
      CHECK(fa.hyps[i].tracks == fb.hyps[i].tracks);
    }
  }
}

}  // namespace

TEST_CASE("a 50-scan run with clutter finds and keeps the objects of a scripted scene", "[filter][scene]") {
  GlmbFilter f(scene_mission(), 11);
  const SceneRun run = run_scene(f, 50, 99);
  const FactoredGlmb& g = f.belief();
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
  for (const auto& fac : f.belief().factors) {
    for (const auto& tr : fac.tracks) {
      if (const auto* c = tr.cloud()) {
        double s = 0.0;
        for (double lw : c->log_w) s += std::exp(lw);
        CHECK_THAT(s, WithinAbs(1.0, 1e-9));
      }
    }
    CHECK(static_cast<int>(fac.hyps.size()) <= f.mission().filter.max_hypotheses);
  }
}

TEST_CASE("the same seed gives the same output bit for bit", "[filter][scene]") {
  GlmbFilter a(scene_mission(), 21), b(scene_mission(), 21), c(scene_mission(), 22);
  const SceneRun ra = run_scene(a, 25, 8), rb = run_scene(b, 25, 8), rc = run_scene(c, 25, 8);
  CHECK(ra.pmfs == rb.pmfs);
  CHECK(ra.entropies == rb.entropies);
  check_same_hypotheses(a.belief(), b.belief());
  CHECK(ra.entropies != rc.entropies);  // another seed, other particles
}

TEST_CASE("a cancelled step throws and leaves the filter as it was, and an unset flag changes nothing", "[filter][scene][cancel]") {
  // Filter a steps with a flag that is never set, and at every fifth scan first with a set
  // flag (which must throw Cancelled and change nothing); filter b never sees a flag. Both
  // must give the same beliefs bit for bit.
  GlmbFilter a(scene_mission(), 21), b(scene_mission(), 21);
  Rng rng(8);
  SensorModel sensor(a.mission().sensor);
  std::vector<Vec2> truth{{590, 585}, {630, 610}, {570, 640}};
  std::atomic<bool> never{false}, set{true};
  int cancelled = 0;
  for (int t = 0; t < 25; ++t) {
    for (auto& x : truth) x += Vec2(rng.normal(), rng.normal());
    const Vec2 agent = t < 10 ? Vec2(400 + 20.0 * t, 600) : Vec2(600, 610);
    const SimulatedScan sc = simulate_scan(t, agent, truth, sensor, rng);
    if (t % 5 == 0) {
      const auto pmf = a.belief().cardinality();
      const int updates = a.updates();
      try {
        (void)a.step(sc.scan, nullptr, &set);
      } catch (const Cancelled&) {
        ++cancelled;
      }
      CHECK(a.belief().cardinality() == pmf);
      CHECK(a.updates() == updates);
    }
    REQUIRE(a.step(sc.scan, nullptr, &never) == std::nullopt);
    REQUIRE(b.step(sc.scan) == std::nullopt);
    CHECK(a.belief().cardinality() == b.belief().cardinality());
  }
  CHECK(cancelled == 5);
  check_same_hypotheses(a.belief(), b.belief());
  for (std::size_t k = 0; k < a.belief().factors.size(); ++k) {
    const Glmb &fa = a.belief().factors[k], &fb = b.belief().factors[k];
    REQUIRE(fa.tracks.size() == fb.tracks.size());
    for (std::size_t i = 0; i < fa.tracks.size(); ++i)
      if (const auto* ca = fa.tracks[i].cloud()) {
        REQUIRE(fb.tracks[i].cloud());
        CHECK(ca->px == fb.tracks[i].cloud()->px);
        CHECK(ca->log_w == fb.tracks[i].cloud()->log_w);
      }
  }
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
  Glmb g = only_factor(init.belief());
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

TEST_CASE("with P_S = 1 a found object left unseen for 300 steps keeps its existence exactly", "[filter][survival]") {
  // The world's objects do not leave (science brief section 2), and the model says so: a GM
  // track out of view keeps r to the last bit; only its position spreads, by the random walk.
  Mission m = test::small_mission({1.0});  // no prior objects
  REQUIRE(m.survival == 1.0);
  REQUIRE(m.motion.sigma == 0.1);
  m.birth.enabled = false;
  Glmb g;
  Gaussian found;
  found.mean << 900, 900, 0, 0;
  found.cov = Vec4(25, 25, 0, 0).asDiagonal();
  g.tracks.push_back(Track{Label::birth(0, 0), std::make_shared<TrackDensity>(found)});
  g.hyps = {Hypothesis{{}, std::log(0.2)}, Hypothesis{{0}, std::log(0.8)}};
  GlmbFilter f(m, std::move(g), 3);
  const double r0 = to_lmb(f.belief()).components.at(0).r;
  REQUIRE(r0 == Approx(0.8).epsilon(1e-12));
  for (int t = 1; t <= 300; ++t) REQUIRE(f.step(scan_at(t, Vec2(100, 100))) == std::nullopt);
  const Lmb lmb = to_lmb(f.belief());
  REQUIRE(lmb.components.size() == 1);
  const LmbComponent& c = lmb.components.front();
  CHECK(c.r == r0);
  REQUIRE(c.gm.size() == 1);
  CHECK_THAT(c.gm.front().g.cov(0, 0), WithinAbs(25.0 + 300 * 0.01, 1e-9));
  CHECK_THAT(c.gm.front().g.cov(1, 1), WithinAbs(25.0 + 300 * 0.01, 1e-9));
  CHECK(c.gm.front().g.mean == found.mean);
  const auto est = estimate(f.belief(), lmb);
  REQUIRE(est.size() == 1);
  CHECK(est.front().r == r0);
}

TEST_CASE("with P_S = 1 a clutter-born track dies by negative information under the sensor", "[filter][survival]") {
  // Nothing dies by time, so a false track must die where the sensor looks and sees nothing:
  // a clutter point makes a birth, a second one at the same place confirms it, and then 20
  // empty scans with the place in view leave r below 0.05.
  Mission m = test::small_mission({1.0});  // no prior objects: every track is a birth
  REQUIRE(m.survival == 1.0);
  m.sensor.clutter_rate = 1.0;
  GlmbFilter f(m, 5);
  const Vec2 agent(600, 600), clutter(630, 610);
  REQUIRE(f.step(scan_at(0, agent, {clutter})) == std::nullopt);
  REQUIRE(f.pending_births().size() == 1);
  REQUIRE(f.step(scan_at(1, agent, {clutter + Vec2(1, -1)})) == std::nullopt);
  const auto r_of_births = [&] {
    double r = 0.0;
    for (const auto& c : to_lmb(f.belief()).components) r = std::max(r, c.r);
    return r;
  };
  const double confirmed = r_of_births();
  INFO("r after the confirming clutter point: " << confirmed);
  CHECK(confirmed > 0.05);  // the clutter made a track worth killing
  double r = confirmed;
  for (int t = 2; t < 22; ++t) {
    REQUIRE(f.step(scan_at(t, agent)) == std::nullopt);
    const double now = r_of_births();
    CHECK(now <= r);  // every empty look lowers it
    r = now;
  }
  CHECK(r < 0.05);
  // Out of view, the same track would have kept its existence (no time decay at P_S = 1).
  GlmbFilter g(m, 5);
  REQUIRE(g.step(scan_at(0, agent, {clutter})) == std::nullopt);
  REQUIRE(g.step(scan_at(1, agent, {clutter + Vec2(1, -1)})) == std::nullopt);
  for (int t = 2; t < 22; ++t) REQUIRE(g.step(scan_at(t, Vec2(100, 100))) == std::nullopt);
  double kept = 0.0;
  for (const auto& c : to_lmb(g.belief()).components) kept = std::max(kept, c.r);
  CHECK(kept == Approx(confirmed).epsilon(1e-9));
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
    CHECK_THAT(total_weight(f.belief()), WithinAbs(1.0, 1e-9));
  }
  const Lmb lmb = to_lmb(f.belief());
  CHECK(std::isfinite(lmb_entropy(lmb, EntropyParams::of(m.filter))));
  // The object under the sensor has been found.
  bool found = false;
  for (const auto& c : lmb.components)
    found = found || (c.kind() == TrackKind::Gm && c.r > 0.5 && (c.moments().pos_mean() - truth[0]).norm() < 15.0);
  CHECK(found);
}

// --- The factored belief against a brute-force joint GLMB update ---------------------------
//
// The reference enumerates every hypothesis of the product of the factors and every
// association map of each (died, missed, or detected by one measurement, each measurement
// used at most once), with no pruning and no gate, and merges children with the same labels
// and histories (eq. 4-6). It knows nothing of factors, groups or Gibbs sampling.
namespace brute {

struct Obj {
  Label label;
  Gaussian g;          // GM tracks
  const ParticleCloud* cloud = nullptr;  // SMC tracks (one step at t = 0 only), kept alive by:
  std::shared_ptr<TrackDensity> density;
  std::string hist;    // association history
};
struct Hyp {
  std::vector<Obj> objs;  // sorted by label
  double w;
};

std::vector<Hyp> product(const FactoredGlmb& b) {
  std::vector<Hyp> out{Hyp{{}, 1.0}};
  for (const auto& f : b.factors) {
    std::vector<Hyp> next;
    for (const auto& h : out)
      for (const auto& fh : f.hyps) {
        Hyp c = h;
        c.w *= std::exp(fh.log_w);
        for (int t : fh.tracks) {
          const Track& tr = f.tracks[static_cast<std::size_t>(t)];
          Obj o;
          o.label = tr.label;
          if (tr.gaussian()) o.g = *tr.gaussian();
          o.cloud = tr.cloud();
          o.density = tr.density;
          c.objs.push_back(o);
        }
        std::sort(c.objs.begin(), c.objs.end(), [](const Obj& a, const Obj& b) { return a.label < b.label; });
        next.push_back(std::move(c));
      }
    out = std::move(next);
  }
  return out;
}

std::vector<Hyp> step(const std::vector<Hyp>& in, const Scan& scan, int steps, const Mission& m) {
  const MotionModel motion(m.motion);
  const SensorModel s(m.sensor);
  const double kappa = m.sensor.clutter_rate / (std::numbers::pi * m.sensor.r_out * m.sensor.r_out);
  const Mat2 R = Mat2::Identity() * m.sensor.sigma * m.sensor.sigma;
  const std::size_t nz = scan.detections_m.size();
  std::map<std::string, Hyp> children;
  for (const Hyp& h : in) {
    std::vector<Obj> pred = h.objs;
    for (auto& o : pred)
      for (int k = 0; k < steps; ++k) o.g = motion.predict(o.g);
    // Recursive enumeration of the maps.
    std::vector<int> used(nz, 0);
    std::vector<Obj> kept;
    std::function<void(std::size_t, double)> rec = [&](std::size_t k, double w) {
      if (w == 0.0) return;
      if (k == pred.size()) {
        std::string key;
        for (const auto& o : kept) key += o.label.str() + o.hist + ";";
        auto [it, fresh] = children.try_emplace(key, Hyp{kept, 0.0});
        it->second.w += w;
        return;
      }
      const Obj& o = pred[k];
      const bool is_smc = o.cloud != nullptr;
      const double ps = std::pow(is_smc ? m.prior_survival : m.survival, steps);
      rec(k + 1, w * (1.0 - ps));  // died
      // Missed: <1 - P_D, p>.
      double miss = 0.0;
      if (is_smc) {
        for (std::size_t i = 0; i < o.cloud->size(); ++i)
          miss += std::exp(o.cloud->log_w[i]) * (1.0 - s.p_d(scan.agent_m, o.cloud->px[i], o.cloud->py[i]));
      } else {
        miss = 1.0 - s.p_d(scan.agent_m, o.g.mean(0), o.g.mean(1));
      }
      Obj om = o;
      om.hist += "|0";
      kept.push_back(om);
      rec(k + 1, w * ps * miss);
      kept.pop_back();
      for (std::size_t j = 0; j < nz; ++j) {
        if (used[j]) continue;
        const Vec2& z = scan.detections_m[j];
        double lik = 0.0;
        Obj od = o;
        if (is_smc) {
          for (std::size_t i = 0; i < o.cloud->size(); ++i) {
            const Vec2 e = z - Vec2(o.cloud->px[i], o.cloud->py[i]);
            lik += std::exp(o.cloud->log_w[i]) * s.p_d(scan.agent_m, o.cloud->px[i], o.cloud->py[i]) *
                   std::exp(-0.5 * e.squaredNorm() / R(0, 0)) / (2 * std::numbers::pi * R(0, 0));
          }
        } else {
          const Mat2 S = o.g.pos_cov() + R;
          const Vec2 e = z - o.g.pos_mean();
          lik = s.p_d(scan.agent_m, o.g.mean(0), o.g.mean(1)) * std::exp(-0.5 * e.dot(S.inverse() * e)) /
                (2 * std::numbers::pi * std::sqrt(S.determinant()));
          const Eigen::Matrix<double, 4, 2> K = o.g.cov.leftCols<2>() * S.inverse();
          od.g.mean = o.g.mean + K * e;
          od.g.cov = o.g.cov - K * o.g.cov.topRows<2>();
        }
        od.hist += "|" + std::to_string(j + 1);
        used[j] = 1;
        kept.push_back(od);
        rec(k + 1, w * ps * lik / kappa);
        kept.pop_back();
        used[j] = 0;
      }
    };
    rec(0, h.w);
  }
  std::vector<Hyp> out;
  double total = 0.0;
  for (auto& [key, c] : children) total += c.w;
  for (auto& [key, c] : children) {
    c.w /= total;
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<double> cardinality(const std::vector<Hyp>& hs) {
  std::vector<double> p;
  for (const auto& h : hs) {
    if (p.size() <= h.objs.size()) p.resize(h.objs.size() + 1, 0.0);
    p[h.objs.size()] += h.w;
  }
  return p;
}

std::map<Label, double> existence(const std::vector<Hyp>& hs) {
  std::map<Label, double> r;
  for (const auto& h : hs)
    for (const auto& o : h.objs) r[o.label] += h.w;
  return r;
}

/// The mean position of each label's density, weighted over the hypotheses holding it.
std::map<Label, Vec2> means(const std::vector<Hyp>& hs) {
  std::map<Label, Vec2> sum;
  std::map<Label, double> w;
  for (const auto& h : hs)
    for (const auto& o : h.objs) {
      auto [it, fresh] = sum.try_emplace(o.label, Vec2::Zero());
      it->second += h.w * o.g.pos_mean();
      w[o.label] += h.w;
    }
  for (auto& [l, v] : sum) v /= w[l];
  return sum;
}

}  // namespace brute

namespace {

Glmb gm_factor(std::vector<std::pair<Label, Vec2>> labels, std::vector<std::pair<std::vector<int>, double>> hyps) {
  Glmb g;
  for (const auto& [l, x] : labels) {
    Gaussian d;
    d.mean << x.x(), x.y(), 0, 0;
    d.cov = Vec4(25, 25, 0, 0).asDiagonal();
    g.tracks.push_back(Track{l, std::make_shared<TrackDensity>(d)});
  }
  for (auto& [t, w] : hyps) g.hyps.push_back(Hypothesis{t, std::log(w)});
  return g;
}

void check_against(const GlmbFilter& f, const std::vector<brute::Hyp>& ref, bool means) {
  const auto pf = f.belief().cardinality(), pr = brute::cardinality(ref);
  REQUIRE(pf.size() >= pr.size());
  for (std::size_t n = 0; n < pf.size(); ++n) CHECK_THAT(pf[n], WithinAbs(n < pr.size() ? pr[n] : 0.0, 1e-9));
  const Lmb lmb = to_lmb(f.belief());
  const auto r = brute::existence(ref);
  const auto mu = brute::means(ref);
  for (const auto& [label, rr] : r) {
    const auto it = std::find_if(lmb.components.begin(), lmb.components.end(), [&](const LmbComponent& c) { return c.label == label; });
    if (rr < 1e-12) continue;
    REQUIRE(it != lmb.components.end());
    CHECK_THAT(it->r, WithinAbs(rr, 1e-9));
    if (means) CHECK_THAT((it->moments().pos_mean() - mu.at(label)).norm(), WithinAbs(0.0, 1e-6));
  }
  for (const auto& c : lmb.components) CHECK(r.count(c.label) == 1);
}

Mission exact_mission(double gate) {
  Mission m = test::small_mission({0.0, 1.0});
  m.survival = 0.95;
  m.birth.enabled = false;
  m.sensor.clutter_rate = 0.5;
  m.filter.association = AssociationMethod::Murty;
  m.filter.max_hypotheses = 100000;  // Murty then gives every map: no truncation
  m.filter.prune_threshold = 0.0;
  m.filter.gate = gate;
  return m;
}

FactoredGlmb three_factors(double b_x, Vec2 a2_at) {
  FactoredGlmb b;
  const Label a1 = Label::prior(0, 1), a2 = Label::prior(0, 2), b1 = Label::prior(1, 1), c1 = Label::prior(2, 1);
  b.factors.push_back(gm_factor({{a1, {600, 600}}, {a2, a2_at}}, {{{}, 0.2}, {{0}, 0.5}, {{0, 1}, 0.3}}));
  b.factors.push_back(gm_factor({{b1, {b_x, 600}}}, {{{}, 0.4}, {{0}, 0.6}}));
  b.factors.push_back(gm_factor({{c1, {1000, 1000}}}, {{{}, 0.5}, {{0}, 0.5}}));  // never in view
  return b;
}

}  // namespace

TEST_CASE("the factored belief equals the joint GLMB update when nothing is truncated", "[filter][factors]") {
  // No gate: every detection couples every row in view, so factors A and B are merged and
  // updated as one; C (out of view) is updated alone (it can die).
  const Mission m = exact_mission(1.0);
  const FactoredGlmb start = three_factors(700, Vec2(640, 600));
  GlmbFilter f(m, start, 1);
  GlmbFilter joint(m, joint_glmb(start, 1000), 1);  // the product as one GLMB
  std::vector<brute::Hyp> ref = brute::product(start);
  const std::vector<Scan> scans{scan_at(0, Vec2(650, 600), {{601, 599}, {580, 500}}),
                                scan_at(1, Vec2(650, 600), {{671, 601}}),
                                scan_at(3, Vec2(650, 600), {})};
  int last_t = 0;
  for (const Scan& s : scans) {
    REQUIRE(f.step(s) == std::nullopt);
    REQUIRE(joint.step(s) == std::nullopt);
    ref = brute::step(ref, s, s.t - last_t, m);
    last_t = s.t;
    INFO("scan at t = " << s.t);
    check_against(f, ref, true);
    check_against(joint, ref, true);
  }
  CHECK(f.belief().factors.size() == 2);  // A and B merged, C apart
}

TEST_CASE("factors that no detection couples are updated apart, and still equal the joint update", "[filter][factors]") {
  // With the gate, a detection 5 m from A1 is outside B1's gate (160 m away) and the other way
  // round: A and B stay separate factors. Every term the gate leaves out weighs e^-60 or less
  // (A2 is 80 m from A1's detections).
  const Mission m = exact_mission(0.999);
  const FactoredGlmb start = three_factors(760, Vec2(600, 680));
  GlmbFilter f(m, start, 1);
  std::vector<brute::Hyp> ref = brute::product(start);
  const std::vector<Scan> scans{scan_at(0, Vec2(680, 600), {{601, 599}, {762, 603}}),
                                scan_at(1, Vec2(680, 600), {{758, 600}}), scan_at(2, Vec2(680, 600), {})};
  int last_t = 0;
  for (const Scan& s : scans) {
    StepSummary sum;
    REQUIRE(f.step(s, &sum) == std::nullopt);
    ref = brute::step(ref, s, s.t - last_t, m);
    last_t = s.t;
    INFO("scan at t = " << s.t);
    check_against(f, ref, true);
    CHECK(sum.factors == 3);
    CHECK(sum.groups == (s.t == 0 ? 2 : 3));  // each factor alone (C once time passes: it can die)
  }
}

TEST_CASE("the first update of the prior's particle clouds equals the joint update", "[filter][factors]") {
  // Two clusters in view, one far away; SMC tracks, a scan at t = 0 (no prediction).
  Mission m = exact_mission(0.999);
  m.prior.clusters = {test::gaussian_cluster("near", Vec2(600, 600), 15, {0.2, 0.5, 0.3}),
                      test::gaussian_cluster("side", Vec2(700, 640), 10, {0.6, 0.4}),
                      test::gaussian_cluster("far", Vec2(150, 1100), 30, {0.1, 0.2, 0.7})};
  m.filter.particles = 300;
  GlmbFilter f(m, 5);
  REQUIRE(f.belief().factors.size() == 3);
  const std::vector<brute::Hyp> start = brute::product(f.belief());
  const Scan s = scan_at(0, Vec2(640, 600), {{602, 597}, {698, 641}, {560, 700}});
  REQUIRE(f.step(s) == std::nullopt);
  check_against(f, brute::step(start, s, 0, m), false);
  // The far cluster keeps its prior exactly: r = P(N >= i).
  const Lmb lmb = to_lmb(f.belief());
  for (const auto& c : lmb.components)
    if (c.label.a == 2) CHECK_THAT(c.r, WithinAbs(c.label.b == 1 ? 0.9 : 0.7, 1e-12));
}

TEST_CASE("clusters the sensor never sees keep their prior for 500 scans", "[filter][factors]") {
  // The agent hovers over one cluster with two objects and clutter (1 false detection a scan);
  // three other clusters lie far out of view. Each of their labels keeps r = P(N_c >= i).
  Mission m = test::small_mission({0.1, 0.3, 0.4, 0.2}, 20.0);
  m.sensor.clutter_rate = 1.0;
  m.filter.particles = 200;
  m.prior.clusters.push_back(test::gaussian_cluster("south-west", Vec2(150, 150), 30, {0.1, 0.2, 0.7}));
  m.prior.clusters.push_back(test::gaussian_cluster("south-east", Vec2(1050, 150), 30, {0.5, 0.2, 0.3}));
  m.prior.clusters.push_back(test::gaussian_cluster("north-west", Vec2(150, 1100), 30, {0.0, 0.3, 0.5, 0.2}));
  REQUIRE(!m.validate());
  const std::map<Label, double> prior_r{{Label::prior(1, 1), 0.9}, {Label::prior(1, 2), 0.7},
                                        {Label::prior(2, 1), 0.5}, {Label::prior(2, 2), 0.3},
                                        {Label::prior(3, 1), 1.0}, {Label::prior(3, 2), 0.7},
                                        {Label::prior(3, 3), 0.2}};
  GlmbFilter f(m, 17);
  Rng rng(18);
  const SensorModel sensor(m.sensor);
  std::vector<Vec2> truth{{590, 595}, {615, 610}};
  for (int t = 0; t < 500; ++t) {
    for (auto& x : truth) x += Vec2(rng.normal(), rng.normal());
    REQUIRE(f.step(simulate_scan(t, Vec2(600, 600), truth, sensor, rng).scan) == std::nullopt);
  }
  const Lmb lmb = to_lmb(f.belief());
  for (const auto& [label, r] : prior_r) {
    const auto it = std::find_if(lmb.components.begin(), lmb.components.end(), [&](const LmbComponent& c) { return c.label == label; });
    REQUIRE(it != lmb.components.end());
    INFO(label.str());
    CHECK_THAT(it->r, WithinAbs(r, 0.01));
    CHECK_THAT(it->r, WithinAbs(r, 1e-12));  // exactly, in fact: a factor out of view keeps its weights
  }
  // The cluster under the sensor holds the two objects, found.
  const auto est = estimate(f.belief(), lmb);
  int found = 0;
  for (const auto& e : est) found += e.kind == TrackKind::Gm && (e.moments.pos_mean() - truth[0]).norm() < 15.0 ? 1 : 0;
  for (const auto& e : est) found += e.kind == TrackKind::Gm && (e.moments.pos_mean() - truth[1]).norm() < 15.0 ? 1 : 0;
  CHECK(found >= 2);
}

namespace {

/// A team of two agents (uav1, uav2) over `m`, the second with a sensor of its own.
Mission team_of_two(Mission m) {
  m.agents.resize(2);
  m.agents[1].name = "uav2";
  SensorParams own = m.sensor;
  own.r_in = 60.0;
  own.r_out = 100.0;
  own.p_d = 0.9;
  m.agents[1].sensor = own;
  REQUIRE(!m.validate());
  return m;
}

/// pmf and LMB (r, and the mean of every label) of two filters equal to `tol`.
void check_same_belief(const GlmbFilter& a, const GlmbFilter& b, double tol) {
  const auto pa = a.belief().cardinality(), pb = b.belief().cardinality();
  REQUIRE(pa.size() == pb.size());
  for (std::size_t n = 0; n < pa.size(); ++n) CHECK_THAT(pa[n], WithinAbs(pb[n], tol));
  const Lmb la = to_lmb(a.belief()), lb = to_lmb(b.belief());
  REQUIRE(la.components.size() == lb.components.size());
  for (const auto& c : la.components) {
    const auto it = std::find_if(lb.components.begin(), lb.components.end(), [&](const LmbComponent& k) { return k.label == c.label; });
    REQUIRE(it != lb.components.end());
    INFO(c.label.str());
    CHECK_THAT(c.r, WithinAbs(it->r, tol));
    CHECK_THAT((c.moments().pos_mean() - it->moments().pos_mean()).norm(), WithinAbs(0.0, tol));
    CHECK_THAT(c.moments().pos_cov().norm() - it->moments().pos_cov().norm(), WithinAbs(0.0, tol));
  }
}

}  // namespace

TEST_CASE("a team's scans update the belief one sensor after the other, exactly when nothing is truncated",
          "[filter][team]") {
  // Overlapping fields of view, each agent with its own sensor: the team step equals the
  // brute-force update with the first scan (after the prediction) then the second (no time
  // passing). (The other order differs here by about 1e-5: a GM track's P_D is taken at its
  // mean, which the first sensor's update moves; the order-independence is checked below where
  // it holds exactly.)
  const Mission m = team_of_two(exact_mission(1.0));
  const FactoredGlmb start = three_factors(700, Vec2(640, 600));
  const Scan s0 = agent_scan(0, 2, Vec2(650, 600), {{601, 599}, {580, 500}});
  const Scan s1 = agent_scan(1, 2, Vec2(690, 610), {{699, 602}});
  GlmbFilter f(m, start, 1);
  REQUIRE(f.step(TeamScan{2, {s0, s1}}) == std::nullopt);
  Mission m1 = m;  // the brute force reads the scan's sensor from the mission
  m1.sensor = m.sensor_of(1);
  std::vector<brute::Hyp> ref = brute::step(brute::step(brute::product(start), s0, 2, m), s1, 0, m1);
  check_against(f, ref, true);
}

TEST_CASE("with disjoint fields of view the order of the agents' scans does not change the belief", "[filter][team]") {
  // A cluster of expected objects (SMC) and a found object (GM) under each agent, the fields of
  // view 450 m apart, with the filter's own truncation (pruning, the hypothesis cap) on.
  // Detections fall on the GM tracks only (40 m or more from any particle: outside the SMC gates)
  // and the clouds get negative information without resampling (resample_ess_ratio 0), so every
  // term is deterministic: the belief after (uav1, uav2) equals the one after (uav2, uav1).
  Mission base = test::small_mission({0.2, 0.5, 0.3}, 10.0);
  base.prior.clusters.push_back(test::gaussian_cluster("east", Vec2(1000, 380), 10, {0.3, 0.7}));
  base.birth.enabled = false;
  base.filter.resample_ess_ratio = 0.0;
  base.filter.particles = 400;
  const Mission m = team_of_two(base);
  // Scans are applied in the team's order, so the reverse order is the same team with its two
  // agents swapped (and the scans' agent indices with them).
  Mission swapped = m;
  std::swap(swapped.agents[0], swapped.agents[1]);
  REQUIRE(!swapped.validate());
  FactoredGlmb start = GlmbFilter(m, 11).belief();
  start.factors.push_back(gm_factor({{Label::prior(7, 1), {600, 680}}}, {{{}, 0.3}, {{0}, 0.7}}));
  start.factors.push_back(gm_factor({{Label::prior(8, 1), {1000, 460}}}, {{{}, 0.4}, {{0}, 0.6}}));
  const Vec2 west(600, 640), east(1000, 420);
  GlmbFilter a(m, start, 11), b(swapped, start, 11);
  for (int t = 1; t < 7; ++t) {
    const std::vector<Vec2> zw = t % 2 == 0 ? std::vector<Vec2>{{602, 679}} : std::vector<Vec2>{};
    const std::vector<Vec2> ze = t % 3 == 0 ? std::vector<Vec2>{{1001, 462}} : std::vector<Vec2>{};
    REQUIRE(a.step(TeamScan{t, {agent_scan(0, t, west, zw), agent_scan(1, t, east, ze)}}) == std::nullopt);
    REQUIRE(b.step(TeamScan{t, {agent_scan(0, t, east, ze), agent_scan(1, t, west, zw)}}) == std::nullopt);
    INFO("t = " << t);
    check_same_belief(a, b, 1e-9);
  }
  // The clouds did see the agents (negative information lowered their existence).
  const Lmb lmb = to_lmb(a.belief());
  for (const auto& c : lmb.components)
    if (c.label == Label::prior(0, 1)) CHECK(c.r < 0.8 - 0.01);
}

TEST_CASE("a team scan is checked as a whole and a bad one changes nothing", "[filter][team]") {
  const Mission m = team_of_two(test::small_mission());
  GlmbFilter f(m, 3);
  REQUIRE(f.step(TeamScan{0, {agent_scan(0, 0, Vec2(600, 600))}}) == std::nullopt);  // a subset of the team
  const auto before = f.belief().cardinality();
  const auto bad = [&](TeamScan ts, const std::string& field) {
    const auto e = f.step(ts);
    REQUIRE(e);
    CHECK(e->field == field);
    CHECK(f.belief().cardinality() == before);
    CHECK(f.updates() == 1);
  };
  bad(TeamScan{1, {agent_scan(2, 1, Vec2(600, 600))}}, "/scans/0/agent");
  bad(TeamScan{1, {agent_scan(1, 1, Vec2(600, 600)), agent_scan(0, 1, Vec2(600, 600))}}, "/scans/1/agent");
  bad(TeamScan{1, {agent_scan(0, 1, Vec2(600, 600)), agent_scan(0, 1, Vec2(600, 600))}}, "/scans/1/agent");
  bad(TeamScan{1, {agent_scan(0, 1, Vec2(600, 600)), agent_scan(1, 2, Vec2(600, 600))}}, "/scans/1/t");
  bad(TeamScan{1, {}}, "/scans");
  bad(TeamScan{0, {agent_scan(1, 0, Vec2(600, 600))}}, "/t");  // not after the belief
  // A second scan with zero likelihood (P_D = 1 and an object surely there) fails the whole
  // step: the first scan's update is undone too.
  Mission certain = team_of_two(test::small_mission({0.0, 1.0}, 5.0));
  certain.sensor.p_d = 1.0;
  certain.agents[1].sensor->p_d = 1.0;
  certain.agents[1].sensor->r_in = 100.0;
  certain.agents[1].sensor->r_out = 120.0;
  certain.sensor.clutter_rate = 1e-9;
  certain.agents[1].sensor->clutter_rate = 1e-9;
  certain.birth.enabled = false;
  GlmbFilter g(certain, 5);
  const auto prior = g.belief().cardinality();
  const auto e = g.step(TeamScan{0, {agent_scan(0, 0, Vec2(600, 600), {{601, 600}}), agent_scan(1, 0, Vec2(600, 600))}});
  REQUIRE(e);
  CHECK(e->field == "/scans/1/detections");
  CHECK(g.belief().cardinality() == prior);
  CHECK(g.updates() == 0);
  // One scan: the team form's pointer names it, the one scan's its own field.
  const auto one = g.step(TeamScan{0, {agent_scan(0, 0, Vec2(600, 600))}});
  REQUIRE(one);
  CHECK(one->field == "/scans/0/detections");
  const auto line = g.step(agent_scan(0, 0, Vec2(600, 600)));
  REQUIRE(line);
  CHECK(line->field == "/detections");
  CHECK(g.updates() == 0);
  REQUIRE(g.step(TeamScan{0, {agent_scan(0, 0, Vec2(600, 600), {{601, 600}}), agent_scan(1, 0, Vec2(600, 600), {{600, 601}})}}) ==
          std::nullopt);
}

TEST_CASE("a team of one's team scan is the same step as its scan, bit for bit", "[filter][team]") {
  const Mission m = test::small_mission({0.1, 0.3, 0.6}, 30.0);
  GlmbFilter a(m, 9), b(m, 9);
  Rng rng(4);
  const SensorModel sensor(m.sensor);
  const std::vector<Vec2> truth{{605, 590}, {580, 620}};
  for (int t = 0; t < 20; ++t) {
    const Scan s = simulate_scan(t, Vec2(560 + 5 * t, 600), truth, sensor, rng).scan;
    REQUIRE(a.step(s) == std::nullopt);
    REQUIRE(b.step(TeamScan::of(s)) == std::nullopt);
  }
  check_same_belief(a, b, 0.0);
}
