// GeoJSON of a tick, a plan and a definition: RFC 7946 structure (lon/lat order, closed
// counter-clockwise rings), the values of a known covariance ellipse, the search area to
// GeoJSON and back within 1 mm, every refusal of an import, and GDAL's reading of the output.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include "api/formats/tracks_geojson.h"
#include "tests/support/cli_runner.h"

using nlohmann::json;
using namespace unisat;
using namespace unisat::api;

namespace {

const GeoOrigin kOrigin{45.0, 7.5, 300.0};

json estimate(const std::string& label, const char* kind, double r, double x, double y, json cov) {
  return {{"label", label}, {"kind", kind}, {"r", r}, {"mean", {x, y}}, {"cov", std::move(cov)}};
}

json tick(int t, json estimates, json plan = nullptr) {
  return {{"type", "tick"},
          {"t", t},
          {"agent", {{"x", 600.0}, {"y", 600.0}}},
          {"action", 3},
          {"action_name", "heading 60"},
          {"replanned", false},
          {"plan", std::move(plan)},
          {"detections", json::array()},
          {"estimates", std::move(estimates)},
          {"lmb", json::array()},
          {"cardinality", {0.1, 0.9}},
          {"entropy", 1.5},
          {"hypotheses", 4}};
}

json definition() {
  return {
      {"name", "test"},
      {"workspace", {{"width", 1216.0}, {"height", 1230.0}}},
      {"clusters",
       {{{"name", "north"},
         {"spatial", {{"type", "gaussian"}, {"mean", {300, 900}}, {"cov", {{2500, 0}, {0, 900}}}}},
         {"cardinality", {0.5, 0.5}}},
        {{"name", "field"},  // clockwise
         {"spatial",
          {{"type", "uniform_polygon"},
           {"vertices", {{100, 100}, {100, 400}, {500, 400}, {500, 100}}}}},
         {"cardinality", {0.5, 0.5}}},
        {{"name", "raster"},
         {"spatial",
          {{"type", "grid"},
           {"origin", {10, 20}},
           {"cell", 50},
           {"weights", {{1, 2, 3}, {4, 5, 6}}}}},
         {"cardinality", {1.0}}},
        {{"name", "both"},
         {"spatial",
          {{"type", "mixture"},
           {"components",
            {{{"weight", 0.5},
              {"spatial",
               {{"type", "gaussian"}, {"mean", {900, 900}}, {"cov", {{400, 0}, {0, 400}}}}}},
             {{"weight", 0.5},
              {"spatial",
               {{"type", "uniform_polygon"},
                {"vertices", {{800, 100}, {1000, 100}, {900, 300}}}}}}}}}},
         {"cardinality", {0.0, 1.0}}}}}};
}

/// Shoelace area of a closed ring of [lon, lat] positions (positive counter-clockwise).
double signed_area(const json& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i)
    a += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
         ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  return a / 2.0;
}

void check_ring(const json& ring) {
  REQUIRE(ring.is_array());
  REQUIRE(ring.size() >= 4);
  CHECK(ring.front() == ring.back());
  CHECK(signed_area(ring) > 0.0);
  for (const json& p : ring) CHECK(p.size() == 2);
}

void check_geometry(const json& g) {
  const std::string type = g.at("type");
  if (type == "Polygon") {
    REQUIRE(g.at("coordinates").size() == 1);
    check_ring(g.at("coordinates")[0]);
  } else if (type == "MultiPolygon") {
    for (const json& poly : g.at("coordinates")) {
      REQUIRE(poly.size() == 1);
      check_ring(poly[0]);
    }
  } else if (type == "Point") {
    CHECK(g.at("coordinates").size() == 2);
  } else {
    CHECK(type == "LineString");
    CHECK(g.at("coordinates").size() >= 2);
  }
}

Vec2 local(const EnuFrame& f, const json& p) {
  return f.to_plane(p[1].get<double>(), p[0].get<double>());
}

json features_with(const json& fc, const char* role) {
  json out = json::array();
  for (const json& f : fc.at("features"))
    if (f.at("properties").at("role") == role) out.push_back(f);
  return out;
}

json polygon_of(const EnuFrame& f, const std::vector<Vec2>& closed) {
  json ring = json::array();
  for (const Vec2& p : closed) {
    const GeoPoint g = f.from_plane(p);
    ring.push_back({g.lon, g.lat});
  }
  return {{"type", "Polygon"}, {"coordinates", {ring}}};
}

}  // namespace

TEST_CASE("a tick's FeatureCollection: RFC 7946 structure and properties", "[geojson]") {
  const json t =
      tick(12, json::array({estimate("c0:1", "smc", 0.5, 600, 612.25, {{100, -2.5}, {-2.5, 81}}),
                            estimate("b3:0", "gm", 0.99, 10, 20, {{4, 0}, {0, 4}})}));
  const json fc = tracks_geojson(kOrigin, t, definition());
  CHECK(fc.at("type") == "FeatureCollection");
  const json& fs = fc.at("features");
  REQUIRE(fs.size() == 1 + 4 + 2 * 2 + 1);
  for (const json& f : fs) {
    CHECK(f.at("type") == "Feature");
    check_geometry(f.at("geometry"));
  }
  CHECK(fs[0].at("properties") == json{{"role", "search_area"}});
  CHECK(fs[0].at("geometry").at("type") == "Polygon");
  CHECK(fs[0].at("geometry").at("coordinates")[0].size() == 5);

  CHECK(fs[1].at("properties") ==
        json{{"role", "cluster"}, {"name", "north"}, {"type", "gaussian"}, {"sigma", 2.0}});
  CHECK(fs[1].at("geometry").at("coordinates")[0].size() == 65);
  CHECK(fs[2].at("properties") ==
        json{{"role", "cluster"}, {"name", "field"}, {"type", "uniform_polygon"}});
  CHECK(fs[3].at("properties").at("type") == "grid");
  CHECK(fs[4].at("properties").at("type") == "mixture");
  CHECK(fs[4].at("geometry").at("type") == "MultiPolygon");
  CHECK(fs[4].at("geometry").at("coordinates").size() == 2);

  CHECK(fs[5].at("geometry").at("type") == "Point");
  CHECK(fs[5].at("properties") == json{{"role", "estimate"},
                                       {"label", "c0:1"},
                                       {"kind", "smc"},
                                       {"r", 0.5},
                                       {"cov", {{100, -2.5}, {-2.5, 81}}},
                                       {"t", 12}});
  CHECK(fs[6].at("properties") ==
        json{{"role", "ellipse"}, {"label", "c0:1"}, {"kind", "ellipse"}, {"sigma", 2.0}});
  CHECK(fs[6].at("geometry").at("coordinates")[0].size() == 65);  // 64 vertices, closed
  CHECK(fs[7].at("properties").at("label") == "b3:0");
  CHECK(fs[8].at("properties").at("kind") == "ellipse");
  // The aircraft (a team of one: "uav1") after the estimates.
  CHECK(fs[9].at("geometry").at("type") == "Point");
  CHECK(fs[9].at("properties").at("role") == "agent");
  CHECK(fs[9].at("properties").at("name") == "uav1");

  // Positions are rounded to 1e-9 degree.
  for (const json& p : fs[6].at("geometry").at("coordinates")[0])
    for (const json& d : p)
      CHECK(std::abs(d.get<double>() * 1e9 - std::round(d.get<double>() * 1e9)) < 1e-3);
  // Nothing of the tick without estimates but the definition's shapes and the aircraft.
  CHECK(tracks_geojson(kOrigin, tick(0, json::array()), definition()).at("features").size() == 6);  // the area, four clusters, the aircraft
}

TEST_CASE("positions are [lon, lat]: east increases lon, north lat, by the right amounts",
          "[geojson]") {
  const json t = tick(1, json::array({estimate("east", "gm", 1, 1000, 0, {{1, 0}, {0, 1}}),
                                      estimate("north", "gm", 1, 0, 1000, {{1, 0}, {0, 1}})}));
  json def = definition();
  def.erase("clusters");
  const json fc = tracks_geojson(kOrigin, t, def);
  const json east = features_with(fc, "estimate")[0].at("geometry").at("coordinates");
  const json north = features_with(fc, "estimate")[1].at("geometry").at("coordinates");
  // Radii of curvature at 45 deg: prime vertical N (east), meridian M (north); 1 km north is
  // 1000 / (M + h) rad of lat to well under 1e-7 deg.
  const double a = 6378137.0, e2 = 6.69437999014e-3, s2 = 0.5;
  const double N = a / std::sqrt(1 - e2 * s2), M = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5);
  const double deg = 180.0 / std::numbers::pi;
  CHECK(east[0].get<double>() > kOrigin.lon);
  // East is along the parallel's tangent: 1000 m across from the polar axis at (N + h) cos lat.
  CHECK(east[0].get<double>() - kOrigin.lon ==
        Approx(std::atan2(1000.0, (N + 300) * std::sqrt(s2)) * deg).margin(1e-9));
  CHECK(std::abs(east[1].get<double>() - kOrigin.lat) < 1e-6);  // the tangent plane dips 8 cm south
  CHECK(north[1].get<double>() > kOrigin.lat);
  CHECK(north[1].get<double>() - kOrigin.lat == Approx(1000.0 / (M + 300) * deg).margin(1e-7));
  CHECK(north[0].get<double>() == Approx(kOrigin.lon).margin(1e-12));
}

TEST_CASE("the 2-sigma ellipse of a known covariance", "[geojson]") {
  // Eigenvalues 400 and 100 along 45 and 135 degrees: 2-sigma semi-axes of 40 m and 20 m.
  const Vec2 mean(100, 200);
  Mat2 cov;
  cov << 250, 150, 150, 250;
  const auto ring = covariance_ellipse(mean, cov, 2.0, 64);
  REQUIRE(ring.size() == 65);
  CHECK(ring.front() == ring.back());
  const double h = std::sqrt(0.5);
  CHECK((ring[0] - (mean + 40 * Vec2(h, h))).norm() < 1e-9);
  CHECK((ring[16] - (mean + 20 * Vec2(-h, h))).norm() < 1e-9);
  CHECK((ring[32] - (mean - 40 * Vec2(h, h))).norm() < 1e-9);
  const Mat2 inv = cov.inverse();
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    const Vec2 d = ring[i] - mean;
    CHECK(d.dot(inv * d) == Approx(4.0).epsilon(1e-12));
    area += ring[i].x() * ring[i + 1].y() - ring[i + 1].x() * ring[i].y();
  }
  // An inscribed 64-gon of the ellipse: (n / 2) sin(2 pi / n) a b.
  CHECK(area / 2 == Approx(32 * std::sin(2 * std::numbers::pi / 64) * 40 * 20).epsilon(1e-12));

  // The same ellipse in the tick's GeoJSON, read back to local metres within 1 mm.
  json c = {{250, 150}, {150, 250}};
  json def = definition();
  def.erase("clusters");
  const json fc =
      tracks_geojson(kOrigin, tick(3, json::array({estimate("c0:1", "gm", 1, 100, 200, c)})), def);
  const json geo = features_with(fc, "ellipse")[0].at("geometry").at("coordinates")[0];
  REQUIRE(geo.size() == 65);
  const EnuFrame f(kOrigin);
  for (std::size_t i = 0; i < 65; ++i) CHECK((local(f, geo[i]) - ring[i]).norm() < 1e-3);

  // Axis-aligned and circular covariances; no ellipse without a positive definite one.
  Mat2 diag;
  diag << 400, 0, 0, 100;
  CHECK((covariance_ellipse(mean, diag, 2.0, 64)[0] - (mean + Vec2(40, 0))).norm() < 1e-12);
  CHECK((covariance_ellipse(mean, diag, 2.0, 64)[16] - (mean + Vec2(0, 20))).norm() < 1e-12);
  CHECK((covariance_ellipse(mean, Mat2::Identity() * 9, 1.0, 4)[1] - (mean + Vec2(0, 3))).norm() <
        1e-12);
  Mat2 singular;
  singular << 1, 1, 1, 1;
  CHECK(covariance_ellipse(mean, singular, 2.0, 64).empty());
  CHECK(covariance_ellipse(mean, -Mat2::Identity(), 2.0, 64).empty());
  CHECK(covariance_ellipse(mean, Mat2::Constant(std::nan("")), 2.0, 64).empty());
  CHECK(covariance_ellipse(Vec2(std::nan(""), 0), diag, 2.0, 64).empty());
}

TEST_CASE("clusters: Gaussian ellipses, polygons made counter-clockwise, grid extents",
          "[geojson]") {
  const EnuFrame f(kOrigin);
  const json fs =
      features_with(tracks_geojson(kOrigin, tick(0, json::array()), definition()), "cluster");
  REQUIRE(fs.size() == 4);
  const json field = fs[1].at("geometry").at("coordinates")[0];
  // Given clockwise from (100, 100): reversed to (500, 100), (500, 400), (100, 400), (100, 100).
  REQUIRE(field.size() == 5);
  const Vec2 expect[] = {{500, 100}, {500, 400}, {100, 400}, {100, 100}, {500, 100}};
  for (int i = 0; i < 5; ++i) CHECK((local(f, field[i]) - expect[i]).norm() < 1e-3);
  const json grid = fs[2].at("geometry").at("coordinates")[0];
  const Vec2 corners[] = {{10, 20}, {160, 20}, {160, 120}, {10, 120}, {10, 20}};
  for (int i = 0; i < 5; ++i) CHECK((local(f, grid[i]) - corners[i]).norm() < 1e-3);
  const json north = fs[0].at("geometry").at("coordinates")[0];
  CHECK((local(f, north[0]) - Vec2(400, 900)).norm() < 1e-3);   // 2 sqrt(2500) east of the mean
  CHECK((local(f, north[16]) - Vec2(300, 960)).norm() < 1e-3);  // 2 sqrt(900) north
  // A cluster without a name is cluster<i>.
  json def = definition();
  def["clusters"][2].erase("name");
  CHECK(features_with(tracks_geojson(kOrigin, tick(0, json::array()), def), "cluster")[2]
            .at("properties")
            .at("name") == "cluster2");
}

TEST_CASE("an estimate with a null mean has a null geometry, and null covariances no ellipse",
          "[geojson]") {
  json t = tick(2, json::array({estimate("c0:1", "smc", 0.5, 1, 2, {{1, 0}, {0, 1}}),
                                estimate("c0:2", "smc", 0.5, 1, 2, {{1, 0}, {0, 1}})}));
  t["estimates"][0]["mean"][0] = nullptr;
  t["estimates"][1]["cov"][1][1] = nullptr;
  json def = definition();
  def.erase("clusters");
  const json fc = tracks_geojson(kOrigin, t, def);
  const json est = features_with(fc, "estimate");
  REQUIRE(est.size() == 2);
  CHECK(est[0].at("geometry").is_null());
  CHECK(est[1].at("geometry").at("type") == "Point");
  CHECK(est[1].at("properties").at("cov")[1][1].is_null());
  CHECK(features_with(fc, "ellipse").empty());
}

TEST_CASE("the plan as LineStrings, and an empty collection without a plan", "[geojson]") {
  CHECK(plan_geojson(kOrigin, tick(0, json::array())) ==
        json{{"type", "FeatureCollection"}, {"features", json::array()}});
  const json plan = {
      {"planned_at", 10},
      {"from", {600, 600}},
      {"best", 1},
      {"action_name", "heading 0"},
      {"waypoints", {{610, 600}, {620, 600}, {630, 600}}},
      {"candidates",
       {{{"action", 0},
         {"action_name", "stay"},
         {"value", 0.5},
         {"path", {{600, 600}, {600, 600}}}},
        {{"action", 1},
         {"action_name", "heading 0"},
         {"value", 1.25},
         {"path", {{600, 600}, {630, 600}}}},
        {{"action", 2}, {"action_name", "heading 180"}, {"value", 0.75}, {"path", {{600, 600}}}}}}};
  const json fc = plan_geojson(kOrigin, tick(12, json::array(), plan));
  CHECK(fc.at("type") == "FeatureCollection");
  const json& fs = fc.at("features");
  REQUIRE(fs.size() == 4);
  for (const json& f : fs) check_geometry(f.at("geometry"));
  CHECK(fs[0].at("properties") ==
        json{{"role", "plan"}, {"planned_at", 10}, {"action", 1}, {"action_name", "heading 0"}});
  const json line = fs[0].at("geometry").at("coordinates");
  REQUIRE(line.size() == 4);  // from, then the waypoints
  const EnuFrame f(kOrigin);
  CHECK((local(f, line[0]) - Vec2(600, 600)).norm() < 1e-3);
  CHECK((local(f, line[3]) - Vec2(630, 600)).norm() < 1e-3);
  CHECK(line[3][0].get<double>() > line[0][0].get<double>());
  CHECK(fs[1].at("properties") == json{{"role", "candidate"},
                                       {"action", 0},
                                       {"action_name", "stay"},
                                       {"value", 0.5},
                                       {"chosen", false}});
  CHECK(fs[2].at("properties").at("chosen") == true);
  CHECK(fs[3].at("properties").at("chosen") == false);
  CHECK(fs[3].at("geometry").at("coordinates").size() == 2);  // one position, twice
}

TEST_CASE("search area: local -> GeoJSON -> local within 1 mm at several latitudes", "[geojson]") {
  const std::vector<Vec2> shape{{0, 0},      {1800, -300}, {2000, 1500},
                                {900, 2000}, {-400, 1200}, {300, 600}};
  for (const GeoOrigin o :
       {GeoOrigin{0, 0, 0}, GeoOrigin{45, 7.5, 300}, GeoOrigin{-33.9, 151.2, 40},
        GeoOrigin{78, 15.6, 0}, GeoOrigin{0.5, 179.99, 10}}) {
    INFO("origin " << o.lat << ", " << o.lon);
    // The workspace, through the tick's own FeatureCollection (its first feature).
    const json fc = tracks_geojson(o, tick(0, json::array()), definition());
    const auto area = search_area_from_geojson(o, fc);
    REQUIRE(std::holds_alternative<std::vector<std::array<double, 2>>>(area));
    const auto& v = std::get<0>(area);
    REQUIRE(v.size() == 4);
    const Vec2 corners[] = {{0, 0}, {1216, 0}, {1216, 1230}, {0, 1230}};
    for (int i = 0; i < 4; ++i) CHECK((Vec2(v[i][0], v[i][1]) - corners[i]).norm() < 1e-3);
    // A clockwise polygon cluster: its feature comes back counter-clockwise.
    const json field = features_with(fc, "cluster")[1];
    const auto f2 = search_area_from_geojson(o, field);
    REQUIRE(std::holds_alternative<std::vector<std::array<double, 2>>>(f2));
    const Vec2 expect[] = {{500, 100}, {500, 400}, {100, 400}, {100, 100}};
    for (int i = 0; i < 4; ++i)
      CHECK((Vec2(std::get<0>(f2)[i][0], std::get<0>(f2)[i][1]) - expect[i]).norm() < 1e-3);
    // An irregular polygon up to 2 km out, as a bare rounded geometry: given clockwise, back CCW.
    json def = definition();
    json verts = json::array();
    for (auto it = shape.rbegin(); it != shape.rend(); ++it) verts.push_back({it->x(), it->y()});
    def["clusters"][1]["spatial"]["vertices"] = verts;
    const json g =
        features_with(tracks_geojson(o, tick(0, json::array()), def), "cluster")[1].at("geometry");
    const auto back = search_area_from_geojson(o, g);
    REQUIRE(std::holds_alternative<std::vector<std::array<double, 2>>>(back));
    REQUIRE(std::get<0>(back).size() == shape.size());
    for (std::size_t i = 0; i < shape.size(); ++i) {
      const auto& p = std::get<0>(back)[i];
      CHECK((Vec2(p[0], p[1]) - shape[i]).norm() < 1e-3);
    }
  }
}

TEST_CASE("search area imports: accepted forms and foreign members", "[geojson]") {
  const EnuFrame f(kOrigin);
  const json poly = polygon_of(f, {{0, 0}, {100, 0}, {100, 100}, {0, 0}});
  json with3d = poly;
  for (json& p : with3d["coordinates"][0]) p.push_back(1234.5);
  const json feature = {{"type", "Feature"},
                        {"id", 7},
                        {"bbox", {0, 0, 1, 1}},
                        {"properties", {{"a", 1}}},
                        {"geometry", poly}};
  const json fcoll = {
      {"type", "FeatureCollection"},
      {"name", "drawn"},
      {"crs", {{"type", "name"}}},
      {"features",
       {feature, {{"type", "Feature"}, {"geometry", nullptr}, {"properties", nullptr}}}}};
  // Repeated positions are one vertex.
  json repeats = polygon_of(f, {{0, 0}, {0, 0}, {100, 0}, {100, 100}, {100, 100}, {0, 0}, {0, 0}});
  for (const json& j : {poly, with3d, feature, fcoll, repeats}) {
    INFO(j.dump());
    const auto r = search_area_from_geojson(kOrigin, j);
    REQUIRE(std::holds_alternative<std::vector<std::array<double, 2>>>(r));
    const auto& v = std::get<0>(r);
    REQUIRE(v.size() == 3);
    CHECK(std::hypot(v[1][0] - 100, v[1][1]) < 1e-3);
  }
}

TEST_CASE("search area imports: every refusal names the bad part", "[geojson]") {
  const EnuFrame f(kOrigin);
  const json sq = polygon_of(f, {{0, 0}, {100, 0}, {100, 100}, {0, 100}, {0, 0}});
  auto with = [&](auto edit) {
    json j = sq;
    edit(j);
    return j;
  };
  json many = json::array();
  for (int i = 0; i <= 10001; ++i) {
    const double t = 2 * std::numbers::pi * i / 10001;
    const GeoPoint g = f.from_plane({100 * std::cos(t), 100 * std::sin(t)});
    many.push_back({g.lon, g.lat});
  }
  many.back() = many.front();
  const GeoPoint far = f.from_plane({0, 100001});
  struct Case {
    const char* what;
    json j;
    const char* field;
    const char* reason_has;
  };
  const Case cases[] = {
      {"not an object", json::array({1}), "",
       "must be a GeoJSON Polygon, Feature or FeatureCollection"},
      {"no type", json::object(), "/type", "is required"},
      {"a Point", {{"type", "Point"}, {"coordinates", {7.5, 45}}}, "/type", "got \"Point\""},
      {"a MultiPolygon", with([](json& j) { j["type"] = "MultiPolygon"; }), "/type",
       "the search area is one polygon"},
      {"a Feature without geometry",
       {{"type", "Feature"}, {"geometry", nullptr}},
       "/geometry",
       "must be a Polygon geometry, not null"},
      {"a Feature of a LineString",
       {{"type", "Feature"},
        {"geometry", {{"type", "LineString"}, {"coordinates", json::array()}}}},
       "/geometry/type",
       "must be \"Polygon\" (got \"LineString\")"},
      {"an empty FeatureCollection",
       {{"type", "FeatureCollection"}, {"features", json::array()}},
       "/features",
       "is empty"},
      {"a FeatureCollection without features",
       {{"type", "FeatureCollection"}},
       "/features",
       "is required"},
      {"a FeatureCollection of a geometry",
       {{"type", "FeatureCollection"}, {"features", {sq}}},
       "/features/0/type",
       "must be \"Feature\""},
      {"a FeatureCollection of a Point first",
       {{"type", "FeatureCollection"},
        {"features",
         {{{"type", "Feature"}, {"geometry", {{"type", "Point"}, {"coordinates", {7.5, 45}}}}}}}},
       "/features/0/geometry/type",
       "got \"Point\""},
      {"no coordinates", {{"type", "Polygon"}}, "/coordinates", "is required"},
      {"no ring",
       {{"type", "Polygon"}, {"coordinates", json::array()}},
       "/coordinates",
       "exterior ring"},
      {"a hole", with([&](json& j) { j["coordinates"].push_back(sq["coordinates"][0]); }),
       "/coordinates/1", "holes are not supported"},
      {"3 positions", with([](json& j) {
         j["coordinates"][0].erase(1);
         j["coordinates"][0].erase(1);
       }),
       "/coordinates/0", "at least 4 positions"},
      {"not closed", with([](json& j) { j["coordinates"][0][4] = j["coordinates"][0][3]; }),
       "/coordinates/0/4", "must equal the first position"},
      {"a position of one number", with([](json& j) { j["coordinates"][0][2] = {7.5}; }),
       "/coordinates/0/2", "must be a position"},
      {"a position of four numbers", with([](json& j) {
         j["coordinates"][0][2].push_back(1);
         j["coordinates"][0][2].push_back(2);
       }),
       "/coordinates/0/2", "must be a position"},
      {"a position not an array", with([](json& j) { j["coordinates"][0][2] = "x"; }),
       "/coordinates/0/2", "must be an array"},
      {"lon out of range", with([](json& j) { j["coordinates"][0][1][0] = 180.5; }),
       "/coordinates/0/1/0", "-180..180"},
      {"lat out of range", with([](json& j) { j["coordinates"][0][1][1] = -90.5; }),
       "/coordinates/0/1/1", "-90..90"},
      {"lon not a number", with([](json& j) { j["coordinates"][0][1][0] = "7.5"; }),
       "/coordinates/0/1/0", "must be a number"},
      {"lat null", with([](json& j) { j["coordinates"][0][3][1] = nullptr; }), "/coordinates/0/3/1",
       "must be a number"},
      {"a height not a number", with([](json& j) { j["coordinates"][0][2].push_back(true); }),
       "/coordinates/0/2/2", "must be a number"},
      {"100 km away", with([&](json& j) {
         j["coordinates"][0][2] = {far.lon, far.lat};
       }),
       "/coordinates/0/2", "more than 100 km"},
      {"the other side of the Earth", with([](json& j) {
         j["coordinates"][0][1] = {-172.5, -45};
       }),
       "/coordinates/0/1", "more than 100 km"},
      {"10001 vertices",
       {{"type", "Polygon"}, {"coordinates", {many}}},
       "/coordinates/0",
       "more than 10001 elements"},
      {"2 distinct vertices", polygon_of(f, {{0, 0}, {0, 0}, {100, 0}, {100, 0}, {0, 0}}),
       "/coordinates/0", "fewer than 3 distinct vertices"},
      {"a bow tie", polygon_of(f, {{0, 0}, {100, 100}, {100, 0}, {0, 100}, {0, 0}}),
       "/coordinates/0/0", "from position 0 to 1, which meets the edge from position 2 to 3"},
      {"a figure of eight through a vertex",
       polygon_of(f, {{0, 0}, {100, 0}, {50, 50}, {100, 100}, {0, 100}, {50, 50}, {0, 0}}),
       "/coordinates/0/1", "the polygon must be simple"},
  };
  for (const Case& c : cases) {
    INFO(c.what << ": " << c.j.dump().substr(0, 300));
    const auto r = search_area_from_geojson(kOrigin, c.j);
    REQUIRE(std::holds_alternative<ParamError>(r));
    const ParamError& e = std::get<ParamError>(r);
    CHECK(e.field == c.field);
    CHECK_THAT(e.reason, Catch::Contains(c.reason_has));
  }
  // Folding back along a line: points on the equator are exactly on the plane's x axis.
  const GeoOrigin eq{0, 0, 0};
  const json fold = {{"type", "Polygon"},
                     {"coordinates", {{{0, 0}, {0.002, 0}, {0.001, 0}, {0, 0}}}}};
  const auto r = search_area_from_geojson(eq, fold);
  REQUIRE(std::holds_alternative<ParamError>(r));
  CHECK(std::get<ParamError>(r).field == "/coordinates/0/1");
  CHECK_THAT(std::get<ParamError>(r).reason, Catch::Contains("folds back"));
}

TEST_CASE("GDAL reads the FeatureCollections back (ogrinfo, Debian package gdal-bin)",
          "[geojson]") {
  const char* ogrinfo = "/usr/bin/ogrinfo";
  if (!std::filesystem::exists(ogrinfo))
    FAIL("/usr/bin/ogrinfo is missing: install the Debian package gdal-bin (scripts/setup.sh)");
  auto run = [&](const std::string& args) {
    const auto r = unisat::test::run_command(std::string(ogrinfo) + " " + args);
    INFO(args << "\n" << r.out << r.err);
    REQUIRE(r.exit_code == 0);
    return r.out;
  };
  auto count = [](const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const json t =
      tick(5, json::array({estimate("c0:1", "smc", 0.5, 600, 612.25, {{100, -2.5}, {-2.5, 81}}),
                           estimate("b3:<&\"0'>", "gm", 0.99, 10, 20, {{4, 0}, {0, 4}})}));
  const json fc = tracks_geojson(kOrigin, t, definition());
  const auto file = unisat::test::write_scratch("tracks.geojson", fc.dump());
  const std::string summary = run("-ro -al -so " + file.string());
  CHECK_THAT(summary, Catch::Contains("Feature Count: 10"));
  CHECK_THAT(summary, Catch::Contains("WGS 84"));
  const std::string all = run("-ro -al " + file.string());
  CHECK(count(all, "\n  POLYGON ((") == 1 + 3 + 2);
  CHECK(count(all, "\n  MULTIPOLYGON (((") == 1);
  CHECK(count(all, "\n  POINT (") == 3);  // two estimates and the aircraft
  CHECK_THAT(all, Catch::Contains("b3:<&\"0'>"));
  // The first estimate's point, as GDAL prints it.
  const auto at = all.find("\n  POINT (");
  REQUIRE(at != std::string::npos);
  double lon = 0, lat = 0;
  REQUIRE(std::sscanf(all.c_str() + at, "\n  POINT (%lf %lf)", &lon, &lat) == 2);
  const json p = features_with(fc, "estimate")[0].at("geometry").at("coordinates");
  CHECK(lon == Approx(p[0].get<double>()).margin(1e-9));
  CHECK(lat == Approx(p[1].get<double>()).margin(1e-9));
  CHECK(lon > kOrigin.lon);
  CHECK(lat > kOrigin.lat);

  const json plan = {{"planned_at", 0},
                     {"from", {600, 600}},
                     {"best", 0},
                     {"action_name", "stay"},
                     {"waypoints", {{600, 600}}},
                     {"candidates",
                      {{{"action", 0},
                        {"action_name", "stay"},
                        {"value", 0.5},
                        {"path", {{600, 600}, {600, 600}}}},
                       {{"action", 1},
                        {"action_name", "heading 0"},
                        {"value", 0.25},
                        {"path", {{600, 600}, {600, 700}}}}}}};
  const auto plan_file = unisat::test::write_scratch(
      "plan.geojson", plan_geojson(kOrigin, tick(3, json::array(), plan)).dump());
  const std::string plan_summary = run("-ro -al -so " + plan_file.string());
  CHECK_THAT(plan_summary, Catch::Contains("Geometry: Line String"));
  CHECK_THAT(plan_summary, Catch::Contains("Feature Count: 3"));
  CHECK(count(run("-ro -al " + plan_file.string()), "\n  LINESTRING (") == 3);
}
