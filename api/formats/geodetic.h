// WGS84 geodetic positions and the mission's local frame: the conversions behind every
// geographic export (GeoJSON, Cursor on Target) and import (a search area drawn on a map).
//
// The mission's positions are local metres, x east, y north, z up, in the local tangent plane
// (ENU) at a geodetic origin: the frame whose origin is the origin's ECEF position and whose
// axes are east, north and the ellipsoid normal there. A conversion goes geodetic <-> ECEF <->
// ENU with the exact ellipsoid formulas (WGS84: a = 6378137 m, f = 1/298.257223563,
// e^2 = f (2 - f)):
//
//   geodetic -> ECEF   N = a / sqrt(1 - e^2 sin^2 lat)
//                      X = (N + h) cos lat cos lon, Y = (N + h) cos lat sin lon,
//                      Z = (N (1 - e^2) + h) sin lat
//   ECEF -> geodetic   Bowring's iteration on the parametric latitude to convergence (two or
//                      three rounds near the Earth), h = p cos lat + Z sin lat - a^2 / N:
//                      well below 1 mm from 1 km under the ellipsoid to beyond GNSS orbits
//                      (tested from -1 km to 20200 km, at every latitude)
//   ECEF <-> ENU       d = R (r - r0), R's rows east, north, up at the origin; R^T back.
//
// The mission is planar (z = 0): a 2-D position is on the tangent plane at the origin's
// height. from_plane() gives its latitude and longitude (the height at which it sits is not
// kept), and to_plane() the point of that plane on a latitude/longitude's ellipsoid normal,
// so 2-D positions go to map coordinates and back exactly, whatever height the map gives.
//
// Latitude and longitude are degrees (north and east positive, lon in (-180, 180]), heights
// metres above the WGS84 ellipsoid (not above mean sea level: the geoid is within about
// 100 m of it, which moves 2-D positions 2 km out by about 3 cm).
//
// Origin JSON: {"lat": deg in -90..90, "lon": deg in -180..180, "alt"?: m in -1000..100000,
// default 0}; unknown fields are errors.
#pragma once

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat::api {

inline constexpr double kWgs84A = 6378137.0;                   ///< semi-major axis (m)
inline constexpr double kWgs84F = 1.0 / 298.257223563;         ///< flattening
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);  ///< first eccentricity squared

/// A WGS84 geodetic position: lat and lon in degrees, alt in metres above the ellipsoid.
struct GeoPoint {
  double lat = 0.0;
  double lon = 0.0;
  double alt = 0.0;
};
/// The geodetic position of the local frame's (0, 0, 0).
using GeoOrigin = GeoPoint;

/// Earth-centred, Earth-fixed coordinates (m) of a geodetic position.
Eigen::Vector3d geodetic_to_ecef(const GeoPoint& p);
/// The geodetic position of ECEF coordinates (m); on the polar axis lon is 0.
GeoPoint ecef_to_geodetic(const Eigen::Vector3d& ecef_m);

/// The local tangent plane at an origin, with its rotation computed once.
class EnuFrame {
 public:
  explicit EnuFrame(const GeoOrigin& origin);

  const GeoOrigin& origin() const { return origin_; }
  /// Local metres (east, north, up) -> ECEF and back.
  Eigen::Vector3d enu_to_ecef(const Eigen::Vector3d& enu_m) const;
  Eigen::Vector3d ecef_to_enu(const Eigen::Vector3d& ecef_m) const;
  /// Local metres (east, north, up) -> geodetic and back.
  GeoPoint to_geodetic(const Eigen::Vector3d& enu_m) const;
  Eigen::Vector3d to_enu(const GeoPoint& p) const;
  /// A 2-D mission position (z = 0) -> geodetic (its alt is the plane's height there).
  GeoPoint from_plane(const Vec2& xy_m) const;
  /// The point of the plane z = 0 on the ellipsoid normal of (lat, lon). Meant for points near
  /// the origin: NaN when the normal does not point up through the plane (a quarter of the
  /// Earth away or more), and huge values as it nears that, so callers bound the distance
  /// (tracks_geojson.h: 100 km).
  Vec2 to_plane(double lat_deg, double lon_deg) const;

 private:
  GeoOrigin origin_;
  Eigen::Vector3d origin_ecef_m_;
  Eigen::Matrix3d ecef_to_enu_;  ///< rows: east, north, up
};

/// The origin of a definition or request: `at` is its JSON pointer, prefixed to errors
/// ("/origin/lat"). Unknown fields are errors.
std::variant<GeoOrigin, ParamError> geo_origin_from_json(const nlohmann::json& j,
                                                         const std::string& at);
/// {"lat", "lon", "alt"}; geo_origin_from_json of it gives back the same origin.
nlohmann::json geo_origin_to_json(const GeoOrigin& o);

}  // namespace unisat::api
