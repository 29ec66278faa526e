// Spatial prior densities: validation, sampling, evaluation.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/models/population_prior.h"
#include "engine/models/spatial_density.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

TEST_CASE("uniform polygon: samples inside, pdf is 1/area, bad polygons are named", "[spatial]") {
  UniformPolygonSpatial poly{{{0, 0}, {100, 0}, {100, 50}, {0, 50}}};
  CHECK(!validate(SpatialDensity(poly)));
  Rng rng(1);
  const auto pts = sample_n(poly, 5000, rng);
  Vec2 m = Vec2::Zero();
  for (const auto& p : pts) {
    REQUIRE(polygon_contains(poly.vertices_m, p));
    m += p;
  }
  m /= 5000.0;
  CHECK_THAT(m.x(), WithinAbs(50, 1.5));
  CHECK_THAT(m.y(), WithinAbs(25, 1.0));
  CHECK_THAT(pdf(poly, Vec2(10, 10)), WithinAbs(1.0 / 5000.0, 1e-15));
  CHECK(pdf(poly, Vec2(110, 10)) == 0.0);
  const Vec2 c = mean(SpatialDensity(poly));
  CHECK_THAT(c.x(), WithinAbs(50, 1e-9));

  UniformPolygonSpatial bowtie{{{0, 0}, {10, 10}, {10, 0}, {0, 10}}};
  REQUIRE(validate(SpatialDensity(bowtie)));
  CHECK(validate(SpatialDensity(bowtie))->reason == "is self-intersecting");
  UniformPolygonSpatial flat{{{0, 0}, {10, 0}, {20, 0}}};
  CHECK(validate(SpatialDensity(flat))->reason == "has zero area");
}

TEST_CASE("weighted grid: mass goes to cells by weight", "[spatial]") {
  GridSpatial g;
  g.origin_m = Vec2(100, 200);
  g.cell_m = 10;
  g.weights = {{0, 1}, {3, 0}};  // row 0 is y in [200, 210)
  Rng rng(2);
  int in_01 = 0, in_10 = 0;
  const int n = 40000;
  for (const auto& p : sample_n(g, n, rng)) {
    if (p.x() >= 110 && p.x() < 120 && p.y() >= 200 && p.y() < 210) ++in_01;
    if (p.x() >= 100 && p.x() < 110 && p.y() >= 210 && p.y() < 220) ++in_10;
  }
  CHECK(in_01 + in_10 == n);
  CHECK_THAT(in_10 / double(n), WithinAbs(0.75, 0.01));
  CHECK_THAT(pdf(g, Vec2(105, 215)), WithinAbs(0.75 / 100, 1e-12));
  GridSpatial ragged = g;
  ragged.weights = {{1, 2}, {3}};
  CHECK(validate(SpatialDensity(ragged))->field == "/weights/1");
}

TEST_CASE("mixtures sample by weight and validate their components", "[spatial]") {
  auto mix = std::make_shared<MixtureSpatial>();
  mix->components.push_back({0.25, GaussianSpatial{Vec2(0, 0), Mat2::Identity()}});
  mix->components.push_back({0.75, GaussianSpatial{Vec2(1000, 0), Mat2::Identity()}});
  SpatialDensity d = mix;
  CHECK(!validate(d));
  Rng rng(3);
  int right = 0;
  for (const auto& p : sample_n(d, 20000, rng)) right += p.x() > 500 ? 1 : 0;
  CHECK_THAT(right / 20000.0, WithinAbs(0.75, 0.01));
  CHECK_THAT(mean(d).x(), WithinAbs(750, 1e-9));
  mix->components[1].density = GaussianSpatial{Vec2(1000, 0), Mat2{{1, 2}, {2, 1}}};
  REQUIRE(validate(d));
  CHECK(validate(d)->field == "/components/1/spatial/cov");
}

TEST_CASE("cluster cardinality validation names the entry", "[prior]") {
  Cluster c;
  c.cardinality = {0.5, -0.1, 0.6};
  CHECK(c.validate()->field == "/cardinality/1");
  c.cardinality = {0.5, 0.4};
  CHECK(c.validate()->field == "/cardinality");
  c.cardinality = {0.0, 0.5, 0.5, 0.0};
  CHECK(!c.validate());
  CHECK(c.max_cardinality() == 2);
  CHECK_THAT(c.expected_cardinality(), WithinAbs(1.5, 1e-15));
  CHECK(convolve({0.5, 0.5}, {0.5, 0.5}) == std::vector<double>{0.25, 0.5, 0.25});
}
