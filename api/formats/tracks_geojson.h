// GeoJSON (RFC 7946) of a mission for GIS tools: a tick's estimates, the search area and the
// clusters of the prior, the plan in force; and the inverse for imports, a search area drawn
// on a map.
//
// Conventions. Positions are [lon, lat] (WGS84 degrees, no height: the mission is planar),
// from local metres through the tangent plane at the origin (api/formats/geodetic.h), rounded to
// 1e-9 degree (0.1 mm: a polygon goes to GeoJSON and back within 1 mm; RFC 7946 suggests 6
// decimals, which is 10 cm). Polygon rings are closed (the last position is the first) and
// follow the right-hand rule: exterior rings counter-clockwise (in local metres, and so in lon/lat,
// the projection keeping orientation). Edges are straight in lon/lat, as GeoJSON draws them,
// and not densified: the midpoint of an edge of length L differs from the straight edge in
// local metres by L^2 tan|lat| / (8 R), R the Earth's radius: 8 cm for a 2 km edge at lat 45,
// 37 cm at lat 78 (0.2 mm for the 98 m edges of a 64-vertex ellipse 2 km across at lat 45).
// Rings crossing the antimeridian are not cut (RFC 7946 3.1.9): origins within a search area's
// width of lon 180 give positions on both sides of it. Every feature has a "role" property.
//
// tracks_geojson(origin, tick, definition): a FeatureCollection of
//   {role: "search_area"}          the workspace's boundary, or the rectangle [0, width] x [0, height] (Polygon)
//   {role: "cluster", name, type}  per cluster of definition.clusters: "gaussian" as its 2-sigma
//                                  ellipse (also sigma: 2), "uniform_polygon" as its polygon
//                                  (made counter-clockwise), "grid" as the grid's extent,
//                                  "mixture" as a MultiPolygon of its components' shapes
//   {role: "estimate", label, kind, r, cov, t}   per estimate (Point at its mean; cov in m^2,
//                                  local ENU, as in the tick; r the existence probability)
//   {role: "ellipse", label, kind: "ellipse", sigma: 2}  the estimate's 2-sigma covariance
//                                  ellipse (Polygon of 64 vertices), right after its Point
//   {role: "agent", name, action_name, t}  per aircraft of the team (Point at its position;
//                                  api/wire/tick_team.h), after the estimates
// An estimate whose mean is not finite (a NaN is null in the tick) has a null geometry, and its
// ellipse is left out, as it is when the covariance is not finite and positive definite.
//
// plan_geojson(origin, tick): a FeatureCollection of the plan in force (empty when it is null):
//   {role: "plan", planned_at, action, action_name}  LineString: plan.from, then plan.waypoints
//   {role: "candidate", action, action_name, value, chosen}  LineString per candidate's path
// (a path of one position is that position twice, an empty one a null geometry). A team's tick
// gives every aircraft's plan so, each feature with its aircraft's "agent" name.
//
// `tick` is a stored tick message and `definition` a stored mission definition (the full form
// of api/wire/mission_request.h), trusted to have that shape: a well-formed one throws nothing, one
// missing fields throws nlohmann::json::exception.
//
// search_area_from_geojson(origin, j): a Polygon geometry, a Feature with one, or a
// FeatureCollection whose first feature has one; foreign members (bbox, id, properties, ...)
// are ignored, and so is a position's height. Refused, with the JSON pointer of the bad part:
// any other type, holes, a ring that is not closed, positions that are not 2 or 3 finite numbers
// with lon in -180..180 and lat in -90..90, positions more than 100 km from the origin, more
// than 10000 vertices (10001 positions), fewer than 3 distinct vertices, a self-intersecting ring
// or zero area. Result: the vertices in local metres, counter-clockwise, not closed
// (uniform_polygon's form).
//
// search_area_at_corner_from_geojson(j): the same with the origin put at the south-west corner
// of the area's bounding box in its local plane (alt 0), so every vertex has x, y >= 0 and the
// lowest x and y are exactly 0: a workspace's boundary.
#pragma once

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <variant>
#include <vector>

#include "api/formats/geodetic.h"
#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat::api {

inline constexpr int kEllipseVertices = 64;
inline constexpr double kEllipseSigmas = 2.0;
inline constexpr double kMaxImportRangeM = 100000.0;
inline constexpr std::size_t kMaxImportVertices = 10000;

/// The `sigmas`-sigma ellipse {p : (p - mean)^T cov^-1 (p - mean) = sigmas^2} as a closed ring:
/// `vertices` points counter-clockwise from the end of the major axis (the eigenvector of the
/// larger eigenvalue, the one with x >= 0), then the first again. Empty when cov is not finite
/// and positive definite (its symmetric part is used).
std::vector<Vec2> covariance_ellipse(const Vec2& mean_m, const Mat2& cov_m2, double sigmas,
                                     int vertices);

nlohmann::json tracks_geojson(const GeoOrigin& origin, const nlohmann::json& tick,
                              const nlohmann::json& definition);
nlohmann::json plan_geojson(const GeoOrigin& origin, const nlohmann::json& tick);

std::variant<std::vector<std::array<double, 2>>, ParamError> search_area_from_geojson(
    const GeoOrigin& origin, const nlohmann::json& j);

struct SearchArea {
  GeoOrigin origin;
  std::vector<std::array<double, 2>> vertices_m;
};
std::variant<SearchArea, ParamError> search_area_at_corner_from_geojson(const nlohmann::json& j);

}  // namespace unisat::api
