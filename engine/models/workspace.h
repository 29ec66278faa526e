// The workspace: the rectangle [0, width] x [0, height] in metres (x east, y north), and in it
// an optional search-area polygon. Without one the search area is the whole rectangle. The
// agent flies, and objects live, inside the search area; the rectangle frames the planners'
// grids and the map.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/rng.h"
#include "engine/core/state.h"

namespace unisat {

struct Workspace {
  double width_m = 1216.0;
  double height_m = 1230.0;
  /// A simple polygon inside the rectangle (either orientation, not closed); empty: none.
  std::vector<Vec2> boundary_m;

  /// 1000 km: far beyond a UAV search area, and small enough that every grid, lane and
  /// sample count derived from it stays a bounded integer.
  static constexpr double kMaxSideM = 1e6;
  static constexpr std::size_t kMaxBoundaryVertices = 10000;

  struct Bounds {
    double x_min, y_min, x_max, y_max;
  };

  Validation validate() const;
  bool has_boundary() const { return !boundary_m.empty(); }
  /// In the search area (a point on the polygon's boundary, to 1e-9 of the rectangle's size, is in).
  bool contains(const Vec2& p) const;
  /// The point of the search area nearest to p (p itself when it is inside).
  Vec2 clamp(const Vec2& p) const;
  /// The search area's bounding box (the rectangle without a polygon).
  Bounds bounds() const;
  /// A point uniform over the search area shrunk by `margin_m` on each side of its bounding
  /// box (rejection sampling in the box; after 10 000 misses, the inner box's nearest point of
  /// the area). Without a polygon: exactly two draws, y then x.
  Vec2 sample_uniform(Rng& rng, double margin_m = 0.0) const;
  /// [x_min, x_max] of the search area on the line at y, nullopt off it (a concave polygon's
  /// gaps are inside the span).
  std::optional<std::pair<double, double>> span_at(double y) const;
};

}  // namespace unisat
