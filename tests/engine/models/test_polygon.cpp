// Plane geometry of simple polygons: the sweep's simplicity check against the all-pairs test,
// its bound on hostile input, the nearest boundary point and the span at a y.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/core/rng.h"
#include "engine/models/polygon.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

namespace {

double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}
bool on_seg(const Vec2& a, const Vec2& b, const Vec2& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
}
bool meet(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2), d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  return (d1 == 0 && on_seg(q1, q2, p1)) || (d2 == 0 && on_seg(q1, q2, p2)) || (d3 == 0 && on_seg(p1, p2, q1)) ||
         (d4 == 0 && on_seg(p1, p2, q2));
}
/// The all-pairs test the sweep replaced (non-adjacent edges only).
bool brute_force_intersects(const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (meet(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) return true;
    }
  return false;
}

/// A star-shaped polygon around (500, 500): simple by construction.
std::vector<Vec2> star(Rng& rng, int n) {
  std::vector<Vec2> v;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    const double r = rng.uniform(100, 400);
    v.emplace_back(500 + r * std::cos(a), 500 + r * std::sin(a));
  }
  return v;
}

/// A zig-zag of `teeth` edges across [0, 1000] in x, closed down its west side: simple, and
/// every tooth overlaps every other in x.
std::vector<Vec2> comb(int teeth) {
  std::vector<Vec2> v;
  for (int k = 0; k <= teeth; ++k) v.emplace_back(k % 2 ? 1000.0 : 0.0, k);
  v.emplace_back(-10.0, static_cast<double>(teeth));
  v.emplace_back(-10.0, 0.0);
  return v;
}

}  // namespace

TEST_CASE("the sweep finds what the all-pairs test finds", "[polygon]") {
  Rng rng(7);
  int simple = 0, crossing = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 3 + static_cast<int>(rng.below(12));
    std::vector<Vec2> v;
    if (trial % 2) {
      v = star(rng, n);
    } else {  // random vertices on a small integer grid: crossings, touchings, collinear overlaps
      for (int i = 0; i < n; ++i)
        v.emplace_back(static_cast<double>(rng.below(6)), static_cast<double>(rng.below(6)));
    }
    const SimplicityCheck c = polygon_simplicity(v);
    bool fold = false;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec2 &a = v[i], &b = v[(i + 1) % v.size()], &d = v[(i + 2) % v.size()];
      fold = fold || (orient(a, b, d) == 0 && (a - b).dot(d - b) > 0);
    }
    INFO("trial " << trial << ", " << v.size() << " vertices");
    REQUIRE(c.kind != Simplicity::TooIntricate);
    CHECK((c.kind == Simplicity::SelfIntersecting) == (brute_force_intersects(v) || fold));
    if (c.kind == Simplicity::SelfIntersecting) {
      ++crossing;
      const std::size_t a = c.edge_a, b = c.edge_b, m = v.size();
      REQUIRE(a < b);
      REQUIRE(b < m);
      const bool adjacent = b == a + 1 || (a == 0 && b == m - 1);
      if (!adjacent) CHECK(meet(v[a], v[(a + 1) % m], v[b], v[(b + 1) % m]));
    } else {
      ++simple;
    }
  }
  CHECK(simple > 150);  // both kinds were exercised
  CHECK(crossing > 100);
}

TEST_CASE("a 10 000-vertex outline is checked, and a hostile comb is refused rather than ground through", "[polygon]") {
  // An outline of 10 000 short edges (a wavy coast around (500, 500)).
  Rng rng(3);
  std::vector<Vec2> big;
  for (int i = 0; i < 10000; ++i) {
    const double a = 2 * std::numbers::pi * i / 10000, r = 300 + 50 * std::sin(7 * a) + rng.uniform(-0.05, 0.05);
    big.emplace_back(500 + r * std::cos(a), 500 + r * std::sin(a));
  }
  CHECK(polygon_simplicity(big).kind == Simplicity::Simple);
  std::vector<Vec2> crossed = big;
  std::swap(crossed[10], crossed[5000]);
  CHECK(polygon_simplicity(crossed).kind == Simplicity::SelfIntersecting);

  // Every tooth overlaps every other in x; in y only its neighbours: the y sweep takes it.
  CHECK(polygon_simplicity(comb(3000)).kind == Simplicity::Simple);
  // The comb mapped by (x + y, y - x) (exact on these integers, so still simple): each tooth
  // overlaps about 1000 others on both axes, 10^7 pairs, beyond the bound on both: refused.
  std::vector<Vec2> diagonal = comb(9990);
  for (Vec2& p : diagonal) p = Vec2(p.x() + p.y(), p.y() - p.x());
  CHECK(polygon_simplicity(diagonal).kind == Simplicity::TooIntricate);
  CHECK(polygon_simplicity(diagonal, 100'000'000).kind == Simplicity::Simple);
  CHECK_FALSE(polygon_self_intersects(diagonal));  // unbounded: the same answer as the sweep
  const auto e = validate_simple_polygon(diagonal, 10000);
  REQUIRE(e);
  CHECK_THAT(e->reason, Catch::Contains("too intricate"));
}

TEST_CASE("validate_simple_polygon names the vertex or the reason", "[polygon]") {
  CHECK_FALSE(validate_simple_polygon({{0, 0}, {10, 0}, {0, 10}}, 10));
  CHECK(validate_simple_polygon({{0, 0}, {10, 0}}, 10)->reason == "needs at least 3 vertices");
  CHECK(validate_simple_polygon({{0, 0}, {10, 0}, {0, 10}, {1, 1}}, 3)->reason == "has more than 3 vertices");
  const auto nan = validate_simple_polygon({{0, 0}, {10, 0}, {std::nan(""), 10}}, 10);
  CHECK(nan->field == "/2");
  CHECK(validate_simple_polygon({{0, 0}, {10, 0}, {20, 0}}, 10)->reason == "has zero area");
  CHECK(validate_simple_polygon({{0, 0}, {10, 10}, {10, 0}, {0, 10}}, 10)->reason == "is self-intersecting");
  // A spike folding back along a line is not simple either.
  CHECK(validate_simple_polygon({{0, 0}, {10, 0}, {10, 10}, {10, 5}}, 10)->reason == "is self-intersecting");
}

TEST_CASE("containment, the nearest boundary point and the span at a y", "[polygon]") {
  // An L: [0, 100] x [0, 40] and [0, 40] x [40, 100].
  const std::vector<Vec2> L{{0, 0}, {100, 0}, {100, 40}, {40, 40}, {40, 100}, {0, 100}};
  CHECK(polygon_contains(L, Vec2(20, 80)));
  CHECK_FALSE(polygon_contains(L, Vec2(80, 80)));
  CHECK_THAT(polygon_signed_area(L), WithinAbs(100 * 40 + 40 * 60, 1e-9));
  const auto [q, d] = polygon_nearest_boundary_point(L, Vec2(80, 80));
  CHECK_THAT(d, WithinAbs(40, 1e-12));  // (80, 40) and (40, 80) are both 40 away
  CHECK(((q - Vec2(80, 40)).norm() < 1e-12 || (q - Vec2(40, 80)).norm() < 1e-12));
  CHECK_THAT(polygon_nearest_boundary_point(L, Vec2(120, 20)).second, WithinAbs(20, 1e-12));

  const auto low = polygon_span_at(L, 20);
  REQUIRE(low);
  CHECK(low->first == 0.0);
  CHECK(low->second == 100.0);
  const auto high = polygon_span_at(L, 70);
  REQUIRE(high);
  CHECK(high->second == 40.0);
  const auto top = polygon_span_at(L, 100);  // the top edge, through vertices only
  REQUIRE(top);
  CHECK(top->first == 0.0);
  CHECK(top->second == 40.0);
  CHECK_FALSE(polygon_span_at(L, 100.5));
  CHECK_FALSE(polygon_span_at(L, -1));
}
