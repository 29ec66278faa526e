#include "api/formats/geodetic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "api/wire/json_reader.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;
using json_reader::Bad;
using json_reader::fail;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kB = kWgs84A * (1.0 - kWgs84F);      // semi-minor axis (m)
constexpr double kEp2 = kWgs84E2 / (1.0 - kWgs84E2);  // second eccentricity squared

/// The unit normal of the ellipsoid at (lat, lon), in ECEF.
Eigen::Vector3d normal(double lat_rad, double lon_rad) {
  return {std::cos(lat_rad) * std::cos(lon_rad), std::cos(lat_rad) * std::sin(lon_rad),
          std::sin(lat_rad)};
}

double read_in(const json& v, const std::string& at, double lo, double hi, const char* what) {
  const double d = json_reader::num(v, at);
  if (d < lo || d > hi) fail(at, what);
  return d;
}

}  // namespace

Eigen::Vector3d geodetic_to_ecef(const GeoPoint& p) {
  const double lat = p.lat * kDeg, lon = p.lon * kDeg;
  const double s = std::sin(lat);
  const double n = kWgs84A / std::sqrt(1.0 - kWgs84E2 * s * s);
  return {(n + p.alt) * std::cos(lat) * std::cos(lon), (n + p.alt) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kWgs84E2) + p.alt) * s};
}

GeoPoint ecef_to_geodetic(const Eigen::Vector3d& r) {
  const double x = r.x(), y = r.y(), z = r.z();
  const double p = std::hypot(x, y);
  // Bowring (1976): the parametric latitude beta of the foot of the normal, refined until it
  // stops moving (the first round is already within 0.1 mm near the Earth's surface).
  double beta = std::atan2(z, (1.0 - kWgs84F) * p);
  double lat = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double sb = std::sin(beta), cb = std::cos(beta);
    lat = std::atan2(z + kEp2 * kB * sb * sb * sb, p - kWgs84E2 * kWgs84A * cb * cb * cb);
    const double next = std::atan2((1.0 - kWgs84F) * std::sin(lat), std::cos(lat));
    const bool done = std::abs(next - beta) < 1e-15;
    beta = next;
    if (done) break;
  }
  const double s = std::sin(lat);
  // Well conditioned at every latitude, unlike p / cos(lat) - N near the poles.
  const double h = p * std::cos(lat) + z * s - kWgs84A * std::sqrt(1.0 - kWgs84E2 * s * s);
  return {std::clamp(lat / kDeg, -90.0, 90.0), std::atan2(y, x) / kDeg, h};
}

EnuFrame::EnuFrame(const GeoOrigin& origin)
    : origin_(origin), origin_ecef_m_(geodetic_to_ecef(origin)) {
  const double lat = origin.lat * kDeg, lon = origin.lon * kDeg;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  ecef_to_enu_ << -so, co, 0.0,  // east
      -sl * co, -sl * so, cl,    // north
      cl * co, cl * so, sl;      // up
}

Eigen::Vector3d EnuFrame::enu_to_ecef(const Eigen::Vector3d& enu_m) const {
  return origin_ecef_m_ + ecef_to_enu_.transpose() * enu_m;
}

Eigen::Vector3d EnuFrame::ecef_to_enu(const Eigen::Vector3d& ecef_m) const {
  return ecef_to_enu_ * (ecef_m - origin_ecef_m_);
}

GeoPoint EnuFrame::to_geodetic(const Eigen::Vector3d& enu_m) const {
  return ecef_to_geodetic(enu_to_ecef(enu_m));
}

Eigen::Vector3d EnuFrame::to_enu(const GeoPoint& p) const {
  return ecef_to_enu(geodetic_to_ecef(p));
}

GeoPoint EnuFrame::from_plane(const Vec2& xy_m) const {
  return to_geodetic(Eigen::Vector3d(xy_m.x(), xy_m.y(), 0.0));
}

Vec2 EnuFrame::to_plane(double lat_deg, double lon_deg) const {
  // ECEF is affine in h along the normal n: r(h) = r(0) + h n, so the plane's up coordinate
  // u(h) = u(0) + h (up . n) is zero at h = -u(0) / (up . n).
  const Eigen::Vector3d on_ellipsoid = ecef_to_enu(geodetic_to_ecef({lat_deg, lon_deg, 0.0}));
  const Eigen::Vector3d n = ecef_to_enu_ * normal(lat_deg * kDeg, lon_deg * kDeg);
  if (!(n.z() > 0.0)) return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::Vector3d on_plane = on_ellipsoid - (on_ellipsoid.z() / n.z()) * n;
  return {on_plane.x(), on_plane.y()};
}

std::variant<GeoOrigin, ParamError> geo_origin_from_json(const json& j, const std::string& at) {
  try {
    const json_reader::Object o(j, at, {"lat", "lon", "alt"});
    GeoOrigin g;
    g.lat = read_in(o.field("lat"), o.ptr("lat"), -90.0, 90.0,
                    "must be a number in -90..90 (degrees north, WGS84)");
    g.lon = read_in(o.field("lon"), o.ptr("lon"), -180.0, 180.0,
                    "must be a number in -180..180 (degrees east, WGS84)");
    if (const json* alt = o.find("alt"))
      g.alt = read_in(*alt, o.ptr("alt"), -1000.0, 100000.0,
                      "must be a number in -1000..100000 (metres above the WGS84 ellipsoid)");
    return g;
  } catch (const Bad& b) {
    return b.error;
  }
}

json geo_origin_to_json(const GeoOrigin& o) {
  return {{"lat", o.lat}, {"lon", o.lon}, {"alt", o.alt}};
}

}  // namespace unisat::api
