#include "engine/models/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace unisat {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_intersect(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  auto orient = [](const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - a); };
  auto on_segment = [](const Vec2& a, const Vec2& b, const Vec2& c) {
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
  const double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  if (d1 == 0 && on_segment(q1, q2, p1)) return true;
  if (d2 == 0 && on_segment(q1, q2, p2)) return true;
  if (d3 == 0 && on_segment(p1, p2, q1)) return true;
  if (d4 == 0 && on_segment(p1, p2, q2)) return true;
  return false;
}

}  // namespace

double polygon_signed_area(const std::vector<Vec2>& v) {
  double a = 0.0;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) a += cross(v[i], v[(i + 1) % n]);
  return 0.5 * a;
}

bool polygon_contains(const std::vector<Vec2>& v, const Vec2& p) {
  bool inside = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const Vec2 &a = v[i], &b = v[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

namespace {

/// Intersecting non-adjacent edges by a sweep along one axis (0: x, 1: y) over the edges'
/// extents on it; TooIntricate after max_pair_tests pairs of overlapping extents.
SimplicityCheck sweep(const std::vector<Vec2>& v, int axis, std::size_t max_pair_tests) {
  const std::size_t n = v.size();
  const int other = 1 - axis;
  auto lo = [&](std::size_t e, int k) { return std::min(v[e](k), v[(e + 1) % n](k)); };
  auto hi = [&](std::size_t e, int k) { return std::max(v[e](k), v[(e + 1) % n](k)); };
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lo(a, axis) < lo(b, axis); });
  // Edges whose extent reaches the current edge's low end: any intersecting pair overlaps on the
  // axis, so it meets here when the later of the two (by low end) arrives.
  std::vector<std::size_t> active;
  std::size_t tests = 0;
  for (const std::size_t e : order) {
    const double start = lo(e, axis);
    std::erase_if(active, [&](std::size_t a) { return hi(a, axis) < start; });
    tests += active.size();
    if (tests > max_pair_tests) return {Simplicity::TooIntricate};
    const double e_lo = lo(e, other), e_hi = hi(e, other);
    for (const std::size_t a : active) {
      // Adjacent edges share a vertex by construction; skip them.
      if (a == (e + 1) % n || e == (a + 1) % n) continue;
      if (hi(a, other) < e_lo || lo(a, other) > e_hi) continue;
      if (segments_intersect(v[e], v[(e + 1) % n], v[a], v[(a + 1) % n]))
        return {Simplicity::SelfIntersecting, std::min(a, e), std::max(a, e)};
    }
    active.push_back(e);
  }
  return {};
}

}  // namespace

SimplicityCheck polygon_simplicity(const std::vector<Vec2>& v, std::size_t max_pair_tests) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n && n >= 3; ++i) {
    // Adjacent edges share a vertex: they meet elsewhere only when folding back along a line.
    const Vec2 &a = v[i], &b = v[(i + 1) % n], &c = v[(i + 2) % n];
    if (cross(b - a, c - a) == 0 && (a - b).dot(c - b) > 0)
      return {Simplicity::SelfIntersecting, std::min(i, (i + 1) % n), std::max(i, (i + 1) % n)};
  }
  if (n < 4) return {};  // a triangle's edges are all adjacent
  // Along x; along y when too many edges overlap in x (a comb of long east-west teeth).
  const SimplicityCheck by_x = sweep(v, 0, max_pair_tests);
  return by_x.kind == Simplicity::TooIntricate ? sweep(v, 1, max_pair_tests) : by_x;
}

bool polygon_self_intersects(const std::vector<Vec2>& v) {
  return polygon_simplicity(v, std::numeric_limits<std::size_t>::max()).kind != Simplicity::Simple;
}

Validation validate_simple_polygon(const std::vector<Vec2>& v, std::size_t max_vertices) {
  if (v.size() < 3) return ParamError{"", "needs at least 3 vertices"};
  if (v.size() > max_vertices)
    return ParamError{"", "has more than " + std::to_string(max_vertices) + " vertices"};
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!is_finite(v[i].x()) || !is_finite(v[i].y()))
      return ParamError{std::string(1, '/').append(std::to_string(i)), "must be two finite numbers"};
  // A triangle folds back only when its vertices are collinear: say what that is.
  if (v.size() == 3 && polygon_signed_area(v) == 0.0) return ParamError{"", "has zero area"};
  switch (polygon_simplicity(v).kind) {
    case Simplicity::SelfIntersecting: return ParamError{"", "is self-intersecting"};
    case Simplicity::TooIntricate:
      return ParamError{"", "is too intricate to check for self-intersection (more than " +
                                std::to_string(kMaxEdgePairTests) +
                                " pairs of edges overlap, in x and in y); simplify it"};
    case Simplicity::Simple: break;
  }
  if (!(std::abs(polygon_signed_area(v)) > 0.0)) return ParamError{"", "has zero area"};
  return std::nullopt;
}

std::pair<Vec2, double> polygon_nearest_boundary_point(const std::vector<Vec2>& v, const Vec2& p) {
  Vec2 best = v.front();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Vec2& a = v[i];
    const Vec2 ab = v[(i + 1) % n] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + t * ab;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return {best, std::sqrt(best_d2)};
}

std::optional<std::pair<double, double>> polygon_span_at(const std::vector<Vec2>& v, double y) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Vec2 &a = v[i], &b = v[(i + 1) % n];
    if (a.y() == y) {  // a vertex on the line (the top or bottom of the polygon included)
      lo = std::min(lo, a.x());
      hi = std::max(hi, a.x());
    }
    if ((a.y() > y) != (b.y() > y)) {
      const double x = a.x() + (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  if (!(lo <= hi)) return std::nullopt;
  return std::make_pair(lo, hi);
}

}  // namespace unisat
