#include "engine/models/workspace.h"

#include <algorithm>
#include <string>

#include "engine/models/polygon.h"

namespace unisat {

Validation Workspace::validate() const {
  if (!is_finite(width_m) || width_m <= 0.0 || width_m > kMaxSideM)
    return ParamError{"/width", "must be a number in (0, 1000000] metres"};
  if (!is_finite(height_m) || height_m <= 0.0 || height_m > kMaxSideM)
    return ParamError{"/height", "must be a number in (0, 1000000] metres"};
  if (boundary_m.empty()) return std::nullopt;
  if (auto e = validate_simple_polygon(boundary_m, kMaxBoundaryVertices)) return e->prefixed("/boundary");
  for (std::size_t i = 0; i < boundary_m.size(); ++i) {
    const Vec2& p = boundary_m[i];
    if (p.x() < 0.0 || p.y() < 0.0 || p.x() > width_m || p.y() > height_m)
      return ParamError{"/boundary/" + std::to_string(i), "must lie inside [0, width] x [0, height]"};
  }
  return std::nullopt;
}

bool Workspace::contains(const Vec2& p) const {
  if (!(p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= width_m && p.y() <= height_m)) return false;
  if (boundary_m.empty() || polygon_contains(boundary_m, p)) return true;
  return polygon_nearest_boundary_point(boundary_m, p).second <= 1e-9 * std::max(width_m, height_m);
}

Vec2 Workspace::clamp(const Vec2& p) const {
  const Vec2 q(std::clamp(p.x(), 0.0, width_m), std::clamp(p.y(), 0.0, height_m));
  if (boundary_m.empty() || polygon_contains(boundary_m, q)) return q;
  return polygon_nearest_boundary_point(boundary_m, p).first;
}

Workspace::Bounds Workspace::bounds() const {
  if (boundary_m.empty()) return {0.0, 0.0, width_m, height_m};
  Bounds b{boundary_m[0].x(), boundary_m[0].y(), boundary_m[0].x(), boundary_m[0].y()};
  for (const Vec2& v : boundary_m) {
    b.x_min = std::min(b.x_min, v.x());
    b.y_min = std::min(b.y_min, v.y());
    b.x_max = std::max(b.x_max, v.x());
    b.y_max = std::max(b.y_max, v.y());
  }
  return b;
}

Vec2 Workspace::sample_uniform(Rng& rng, double margin_m) const {
  const Bounds b = bounds();
  Vec2 p;
  for (int i = 0; i < 10000; ++i) {
    // y first: the order g++ evaluated Vec2(uniform(), uniform())'s arguments in, which the
    // seeded results of missions without a polygon were made with.
    const double y = rng.uniform(b.y_min + margin_m, b.y_max - margin_m);
    const double x = rng.uniform(b.x_min + margin_m, b.x_max - margin_m);
    p = Vec2(x, y);
    if (boundary_m.empty() || polygon_contains(boundary_m, p)) return p;
  }
  return clamp(p);
}

std::optional<std::pair<double, double>> Workspace::span_at(double y) const {
  if (boundary_m.empty()) {
    if (y < 0.0 || y > height_m) return std::nullopt;
    return std::make_pair(0.0, width_m);
  }
  return polygon_span_at(boundary_m, y);
}

}  // namespace unisat
