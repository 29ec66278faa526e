// Initial GLMB from the population prior: nested label sets, one independent factor per
// cluster (whose product is the joint GLMB), the hypothesis cap.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "engine/belief/belief_init.h"
#include "engine/belief/factored_glmb.h"
#include "engine/models/population_prior.h"
#include "tests/support/test_support.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

namespace {

PopulationPrior three_clusters() {
  PopulationPrior p;
  p.clusters.push_back(test::gaussian_cluster("a", Vec2(200, 200), 30, {0.1, 0.2, 0.3, 0.4}));
  p.clusters.push_back(test::gaussian_cluster("b", Vec2(800, 300), 50, {0.5, 0.0, 0.5}));
  p.clusters.push_back(test::gaussian_cluster("c", Vec2(600, 900), 40, {0.0, 0.25, 0.25, 0.25, 0.25}));
  return p;
}

}  // namespace

TEST_CASE("the initial cardinality distribution is the convolution of the clusters' pmfs", "[init]") {
  const PopulationPrior prior = three_clusters();
  FilterParams fp;
  fp.particles = 50;
  Rng rng(1);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  // One factor per cluster: 4 + 2 + 4 hypotheses for a joint GLMB of 4 * 2 * 4 = 32
  // (rho_b(1) = 0 is no option).
  CHECK(b.full_hypotheses == 32.0);
  REQUIRE(b.glmb.factors.size() == 3);
  CHECK(b.glmb.hypotheses() == 10);
  CHECK(b.glmb.joint_hypotheses() == 32.0);
  CHECK_THAT(b.dropped_mass, WithinAbs(0.0, 1e-12));
  const auto pmf = b.glmb.cardinality();
  const auto expect = prior.total_cardinality();
  REQUIRE(pmf.size() == expect.size());
  for (std::size_t n = 0; n < pmf.size(); ++n) CHECK_THAT(pmf[n], WithinAbs(expect[n], 1e-12));
  // The product of the factors, formed, has the same pmf and 32 hypotheses.
  const Glmb joint = joint_glmb(b.glmb, 1000);
  CHECK(joint.hyps.size() == 32);
  const auto jp = joint.cardinality();
  REQUIRE(jp.size() == expect.size());
  for (std::size_t n = 0; n < jp.size(); ++n) CHECK_THAT(jp[n], WithinAbs(expect[n], 1e-12));
  // Labels: N_c per cluster, each a particle cloud of the requested size.
  CHECK(b.glmb.tracks() == 3 + 2 + 4);
  for (const auto& f : b.glmb.factors)
    for (const auto& t : f.tracks) {
      REQUIRE(t.cloud() != nullptr);
      CHECK(t.cloud()->size() == 50);
    }
}

TEST_CASE("hypotheses hold nested label sets per cluster", "[init]") {
  PopulationPrior prior;
  prior.clusters.push_back(test::gaussian_cluster("a", Vec2(200, 200), 30, {0.1, 0.2, 0.3, 0.4}));
  FilterParams fp;
  fp.particles = 10;
  Rng rng(2);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  REQUIRE(b.glmb.factors.size() == 1);
  const Glmb& g = b.glmb.factors[0];
  REQUIRE(g.hyps.size() == 4);
  for (const auto& h : g.hyps) {
    const auto k = h.tracks.size();
    for (std::size_t i = 0; i < k; ++i) CHECK(g.tracks[static_cast<std::size_t>(h.tracks[i])].label == Label::prior(0, static_cast<int>(i) + 1));
    CHECK_THAT(std::exp(h.log_w), WithinAbs(prior.clusters[0].cardinality[k], 1e-12));
  }
}

TEST_CASE("a certainly empty cluster gets no factor", "[init]") {
  PopulationPrior prior = three_clusters();
  prior.clusters.push_back(test::gaussian_cluster("none", Vec2(100, 900), 30, {1.0}));
  FilterParams fp;
  fp.particles = 5;
  Rng rng(3);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  CHECK(b.glmb.factors.size() == 3);
}

TEST_CASE("the hypothesis cap keeps each cluster's heaviest options and reports the mass dropped", "[init]") {
  const PopulationPrior prior = three_clusters();
  FilterParams fp;
  fp.particles = 5;
  fp.max_hypotheses = 3;
  Rng rng(3);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  REQUIRE(b.glmb.factors.size() == 3);
  // a: 0.4, 0.3, 0.2 kept (0.9); b: both options (1.0); c: three of the four 0.25 (0.75).
  CHECK(b.glmb.factors[0].hyps.size() == 3);
  CHECK(b.glmb.factors[1].hyps.size() == 2);
  CHECK(b.glmb.factors[2].hyps.size() == 3);
  CHECK_THAT(b.dropped_mass, WithinAbs(1.0 - 0.9 * 1.0 * 0.75, 1e-12));
  for (const auto& f : b.glmb.factors) CHECK_THAT(f.total_weight(), WithinAbs(1.0, 1e-12));
  CHECK_THAT(b.glmb.factors[0].hyps[0].log_w, WithinAbs(std::log(0.4 / 0.9), 1e-12));
  // Cluster a's label 1 (rho(0) = 0.1 dropped, so every kept hypothesis holds it) is kept; the
  // table holds only labels some hypothesis uses.
  CHECK(b.glmb.factors[0].tracks.size() == 3);
}

TEST_CASE("the product of factors keeps the heaviest combinations exactly", "[init]") {
  const PopulationPrior prior = three_clusters();
  FilterParams fp;
  fp.particles = 5;
  Rng rng(3);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  double dropped = 0.0;
  const Glmb joint = joint_glmb(b.glmb, 10, &dropped);
  REQUIRE(joint.hyps.size() == 10);
  // Brute force: every combination's weight, sorted.
  std::vector<double> all;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      for (std::size_t k = 0; k < 5; ++k) {
        const double w = prior.clusters[0].cardinality[i] * prior.clusters[1].cardinality[j] *
                         prior.clusters[2].cardinality[k];
        if (w > 0) all.push_back(w);
      }
  std::sort(all.rbegin(), all.rend());
  double kept = 0.0;
  for (int i = 0; i < 10; ++i) kept += all[static_cast<std::size_t>(i)];
  CHECK_THAT(dropped, WithinAbs(1.0 - kept, 1e-12));
  std::vector<double> got;
  for (const auto& h : joint.hyps) got.push_back(std::exp(h.log_w));
  std::sort(got.rbegin(), got.rend());
  for (int i = 0; i < 10; ++i) CHECK_THAT(got[static_cast<std::size_t>(i)], WithinAbs(all[static_cast<std::size_t>(i)] / kept, 1e-12));
  CHECK_THAT(joint.total_weight(), WithinAbs(1.0, 1e-12));
  // Every hypothesis indexes the compacted table with distinct labels.
  for (const auto& h : joint.hyps)
    for (std::size_t i = 0; i < h.tracks.size(); ++i) {
      REQUIRE(h.tracks[i] < static_cast<int>(joint.tracks.size()));
      if (i) CHECK(h.tracks[i - 1] < h.tracks[i]);
    }
}

TEST_CASE("particle clouds follow the cluster's spatial density", "[init]") {
  PopulationPrior prior;
  prior.clusters.push_back(test::gaussian_cluster("a", Vec2(300, 700), 20, {0.0, 1.0}));
  FilterParams fp;
  fp.particles = 20000;
  Rng rng(4);
  const BeliefInit b = initialise_belief(prior, fp, MotionModel(MotionParams{}), rng);
  const Gaussian g = b.glmb.factors.at(0).tracks.at(0).moments();
  CHECK_THAT(g.mean(0), WithinAbs(300, 0.6));
  CHECK_THAT(g.mean(1), WithinAbs(700, 0.6));
  CHECK_THAT(g.cov(0, 0), WithinAbs(400, 20));
  CHECK_THAT(g.cov(1, 1), WithinAbs(400, 20));
}
