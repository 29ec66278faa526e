// Plane geometry of simple polygons (vertices in metres, either orientation, not closed):
// area, containment, simplicity, the nearest boundary point and the horizontal span at a y.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat {

/// Signed area of a polygon (positive for counter-clockwise vertices).
double polygon_signed_area(const std::vector<Vec2>& v);
/// Even-odd point-in-polygon test (a point on an edge may fall either way).
bool polygon_contains(const std::vector<Vec2>& v, const Vec2& p);

enum class Simplicity { Simple, SelfIntersecting, TooIntricate };
/// Edge i runs from vertex i to vertex i + 1 (the last back to vertex 0). SelfIntersecting names
/// two edges that meet, edge_a < edge_b; adjacent ones (edge_b == edge_a + 1, or 0 and n - 1)
/// when the outline folds back on itself along a line at their shared vertex.
struct SimplicityCheck {
  Simplicity kind = Simplicity::Simple;
  std::size_t edge_a = 0, edge_b = 0;
};
/// Pairs of edges overlapping on the sweep's axis that polygon_simplicity examines on each axis
/// before it gives up (TooIntricate). Real outlines, even of 10 000 vertices, need a few per edge;
/// the bound caps what a hostile polygon costs, where the all-pairs test took 0.9 s at 10 000.
inline constexpr std::size_t kMaxEdgePairTests = 4'000'000;
/// Whether the outline folds back at a vertex or two non-adjacent edges intersect: a sweep over
/// the edges' extents in x, and in y if that meets more than max_pair_tests overlapping pairs.
SimplicityCheck polygon_simplicity(const std::vector<Vec2>& v, std::size_t max_pair_tests = kMaxEdgePairTests);
/// polygon_simplicity with no bound on the work: true unless the polygon is simple.
bool polygon_self_intersects(const std::vector<Vec2>& v);

/// A simple polygon of 3..max_vertices finite vertices with non-zero area; errors name the
/// vertex ("/3") or the whole ("").
Validation validate_simple_polygon(const std::vector<Vec2>& v, std::size_t max_vertices);

/// The point of the polygon's boundary nearest to p, and its distance.
std::pair<Vec2, double> polygon_nearest_boundary_point(const std::vector<Vec2>& v, const Vec2& p);
/// [x_min, x_max] of the polygon's crossings of the line at y (the outer span: a concave
/// polygon's gaps are inside it); nullopt when the line misses the polygon.
std::optional<std::pair<double, double>> polygon_span_at(const std::vector<Vec2>& v, double y);

}  // namespace unisat
