// Geodetic <-> ECEF <-> ENU: checked against the geometry of the ellipsoid itself (a geodetic
// position is the point at height h along the ellipsoid normal n(lat, lon) from a point of the
// ellipsoid), closed-form points 2 km from the origin, the WGS84 derived constants, and round
// trips to well under a millimetre.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "api/formats/geodetic.h"

using nlohmann::json;
using namespace unisat;
using namespace unisat::api;
using Eigen::Vector3d;

namespace {

constexpr double kA = 6378137.0;
constexpr double kB = kA * (1.0 - 1.0 / 298.257223563);
constexpr double kDeg = std::numbers::pi / 180.0;

Vector3d unit_normal(double lat_deg, double lon_deg) {
  const double la = lat_deg * kDeg, lo = lon_deg * kDeg;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

/// `g` is the geodetic position of ECEF `r` to within `tol_m`: r - h n lies on the ellipsoid
/// (x^2 + y^2) / a^2 + z^2 / b^2 = 1, and the ellipsoid's normal there (its gradient) is n.
void check_geodetic_of(const GeoPoint& g, const Vector3d& r, double tol_m) {
  INFO("lat " << g.lat << " lon " << g.lon << " h " << g.alt);
  const Vector3d n = unit_normal(g.lat, g.lon);
  const Vector3d foot = r - g.alt * n;
  const double level =
      (foot.x() * foot.x() + foot.y() * foot.y()) / (kA * kA) + foot.z() * foot.z() / (kB * kB);
  CHECK(std::abs(level - 1.0) * kB / 2.0 < tol_m);  // the radial distance off the ellipsoid
  const Vector3d grad =
      Vector3d(foot.x() / (kA * kA), foot.y() / (kA * kA), foot.z() / (kB * kB)).normalized();
  CHECK(grad.cross(n).norm() * kA < tol_m);  // the angle between the normals, as a distance
  CHECK(grad.dot(n) > 0.0);
}

double dist(const Vector3d& a, const Vector3d& b) { return (a - b).norm(); }

}  // namespace

TEST_CASE("the WGS84 constants and the axis points", "[geodetic]") {
  // NIMA TR8350.2 (3rd edition), the WGS 84 derived geometric constants: b = 6356752.3142 m,
  // e^2 = 6.69437999014e-3.
  CHECK(kWgs84E2 == Approx(6.69437999014e-3).epsilon(1e-12));
  CHECK(geodetic_to_ecef({90, 0, 0}).z() == Approx(6356752.3142).margin(1e-4));
  CHECK(dist(geodetic_to_ecef({0, 0, 0}), {kA, 0, 0}) < 1e-9);
  CHECK(dist(geodetic_to_ecef({0, 90, 0}), {0, kA, 0}) < 1e-6);
  CHECK(dist(geodetic_to_ecef({0, 180, 100}), {-(kA + 100), 0, 0}) < 1e-6);
  CHECK(dist(geodetic_to_ecef({-90, 37, 50}), {0, 0, -(kB + 50)}) < 1e-6);
  const GeoPoint pole = ecef_to_geodetic({0, 0, kB + 10});
  CHECK(pole.lat == Approx(90.0).margin(1e-12));
  CHECK(pole.lat <= 90.0);
  CHECK(std::abs(pole.alt - 10.0) < 1e-6);
}

TEST_CASE("geodetic and ECEF agree with the ellipsoid's geometry from the core to orbit",
          "[geodetic]") {
  for (double lat :
       {-90.0, -89.9999, -60.0, -33.9, -1e-7, 0.0, 1e-7, 12.5, 45.0, 78.0, 89.9999, 90.0}) {
    for (double lon : {-180.0, -120.0, 0.0, 10.0, 151.2, 179.9999}) {
      for (double h : {-1000.0, -10.0, 0.0, 1234.5, 100000.0, 2.02e7}) {
        const Vector3d r = geodetic_to_ecef({lat, lon, h});
        check_geodetic_of({lat, lon, h}, r, 1e-4);  // the forward formula
        const GeoPoint g = ecef_to_geodetic(r);
        check_geodetic_of(g, r, 1e-4);  // the inverse
        CHECK(std::abs(g.alt - h) < 1e-4);
        CHECK(std::abs(g.lat - lat) * kDeg * kA < 1e-4);
        if (std::abs(lat) < 90.0)
          CHECK(std::abs(std::remainder(g.lon - lon, 360.0)) * kDeg * kA * std::cos(lat * kDeg) <
                1e-4);
      }
    }
  }
}

TEST_CASE("points 2 km from the origin, in closed form", "[geodetic]") {
  SECTION("at (0, 0, 0): east lies in the equatorial plane") {
    const EnuFrame f({0, 0, 0});
    const GeoPoint g = f.to_geodetic({2000, 0, 0});  // ECEF (a, 2000, 0)
    CHECK(std::abs(g.lat) * kDeg * kA < 1e-6);
    CHECK(std::abs(g.lon * kDeg - std::atan2(2000.0, kA)) * kA < 1e-6);
    CHECK(std::abs(g.alt - (std::hypot(kA, 2000.0) - kA)) < 1e-6);  // 0.3136 m
    const Vector3d west = f.enu_to_ecef({-2000, 0, 0});
    CHECK(dist(west, {kA, -2000, 0}) < 1e-9);
    CHECK(dist(f.enu_to_ecef({0, 2000, 0}), {kA, 0, 2000}) < 1e-9);
    CHECK(dist(f.enu_to_ecef({0, 0, 2000}), {kA + 2000, 0, 0}) < 1e-9);
    check_geodetic_of(f.to_geodetic({0, 2000, 0}), {kA, 0, 2000}, 1e-4);
  }
  SECTION("at the north pole: north along lon 180, east along lon 90") {
    const EnuFrame f({90, 0, 0});
    CHECK(dist(f.enu_to_ecef({0, -2000, 0}), {2000, 0, kB}) < 1e-6);
    CHECK(dist(f.enu_to_ecef({2000, 0, 0}), {0, 2000, kB}) < 1e-6);
    CHECK(std::abs(f.to_geodetic({2000, 0, 0}).lon - 90.0) < 1e-9);
    CHECK(std::abs(std::abs(f.to_geodetic({0, 2000, 0}).lon) - 180.0) < 1e-9);
  }
  SECTION("up is the ellipsoid normal, and ENU is an isometry with east, north, up axes") {
    for (const GeoOrigin o :
         {GeoOrigin{45, 0, 120}, GeoOrigin{-33.9, 151.2, 40}, GeoOrigin{78, 15.6, 0}}) {
      const EnuFrame f(o);
      const GeoPoint up = f.to_geodetic({0, 0, 2000});
      CHECK(std::abs(up.lat - o.lat) * kDeg * kA < 1e-6);
      CHECK(std::abs(up.lon - o.lon) * kDeg * kA < 1e-6);
      CHECK(std::abs(up.alt - (o.alt + 2000)) < 1e-6);
      const Vector3d r0 = geodetic_to_ecef(o);
      const Vector3d u = unit_normal(o.lat, o.lon);
      const Vector3d e = Vector3d(0, 0, 1).cross(u).normalized();  // east: along the parallel
      const Vector3d n = u.cross(e);
      const Vector3d enu(1200, -1500, 300);
      const Vector3d d = geodetic_to_ecef(f.to_geodetic(enu)) - r0;
      CHECK(std::abs(d.norm() - enu.norm()) < 1e-6);
      CHECK(std::abs(d.dot(e) - enu.x()) < 1e-6);
      CHECK(std::abs(d.dot(n) - enu.y()) < 1e-6);
      CHECK(std::abs(d.dot(u) - enu.z()) < 1e-6);
    }
  }
}

TEST_CASE("local -> geodetic -> local round trips within 1 mm up to 2 km", "[geodetic]") {
  const GeoOrigin origins[] = {{0, 0, 0},           {0, -179.99, 10}, {45, 7.5, 1000},
                               {-33.9, 151.2, -30}, {78, 15.6, 5000}, {-78, -60, 2500}};
  for (const GeoOrigin& o : origins) {
    const EnuFrame f(o);
    double worst = 0.0, worst_plane = 0.0;
    for (double x = -2000; x <= 2000; x += 250) {
      for (double y = -2000; y <= 2000; y += 250) {
        for (double z : {-100.0, 0.0, 350.0}) {
          const Vector3d p(x, y, z);
          worst = std::max(worst, dist(f.to_enu(f.to_geodetic(p)), p));
        }
        const GeoPoint g = f.from_plane({x, y});
        worst_plane = std::max(worst_plane, (f.to_plane(g.lat, g.lon) - Vec2(x, y)).norm());
        // from_plane's height is the plane's there.
        CHECK(std::abs(f.to_enu(g).z()) < 1e-6);
      }
    }
    INFO("origin " << o.lat << ", " << o.lon << ", " << o.alt);
    CHECK(worst < 1e-3);
    CHECK(worst < 1e-6);  // in fact far below: the limit is double rounding of ECEF
    CHECK(worst_plane < 1e-6);
  }
}

TEST_CASE("an origin from JSON: ranges, defaults, unknown fields", "[geodetic]") {
  auto ok = [](const json& j) { return std::get<GeoOrigin>(geo_origin_from_json(j, "/origin")); };
  auto err = [](const json& j) { return std::get<ParamError>(geo_origin_from_json(j, "/origin")); };
  const GeoOrigin o = ok({{"lat", -33.9}, {"lon", 151.2}, {"alt", 40}});
  CHECK(o.lat == -33.9);
  CHECK(o.lon == 151.2);
  CHECK(o.alt == 40);
  CHECK(ok({{"lat", 90}, {"lon", -180}}).alt == 0.0);
  const json back = geo_origin_to_json(o);
  CHECK(back == json{{"lat", -33.9}, {"lon", 151.2}, {"alt", 40.0}});
  const GeoOrigin again = ok(back);
  CHECK((again.lat == o.lat && again.lon == o.lon && again.alt == o.alt));

  struct Case {
    json j;
    const char* field;
    const char* reason_has;
  };
  const Case cases[] = {
      {{{"lat", 90.5}, {"lon", 0}}, "/origin/lat", "-90..90"},
      {{{"lat", -91}, {"lon", 0}}, "/origin/lat", "-90..90"},
      {{{"lat", 0}, {"lon", 180.01}}, "/origin/lon", "-180..180"},
      {{{"lat", 0}, {"lon", 0}, {"alt", 100001}}, "/origin/alt", "-1000..100000"},
      {{{"lat", 0}, {"lon", 0}, {"alt", -1000.5}}, "/origin/alt", "-1000..100000"},
      {{{"lat", "north"}, {"lon", 0}}, "/origin/lat", "must be a number"},
      {{{"lat", 0}, {"lon", nullptr}}, "/origin/lon", "must be a number"},
      {{{"lon", 0}}, "/origin/lat", "is required"},
      {{{"lat", 0}}, "/origin/lon", "is required"},
      {{{"lat", 0}, {"lon", 0}, {"height", 3}}, "/origin/height", "not a known field"},
      {json::array({1, 2}), "/origin", "must be an object"},
  };
  for (const Case& c : cases) {
    INFO(c.j.dump());
    const ParamError e = err(c.j);
    CHECK(e.field == c.field);
    CHECK_THAT(e.reason, Catch::Contains(c.reason_has));
  }
}
