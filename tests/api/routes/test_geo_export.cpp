// The geodetic exports of a running server (api/routes/geo_export.h): a mission with an origin gives
// its tracks as GeoJSON (read back by GDAL's ogrinfo) and as CoT events, and its plan as
// GeoJSON; a mission without one is 409, bad formats 422, unknown ticks 404.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "api/formats/cot.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;

namespace {

// Near Zurich: 1 degree of latitude ~ 111 km, of longitude ~ 75 km.
const json kOrigin = {{"lat", 47.3769}, {"lon", 8.5417}, {"alt", 408.0}};

std::string ogrinfo(const std::string& args) {
  const auto r = run_command("/usr/bin/ogrinfo " + args);
  INFO(args << "\n" << r.out << r.err);
  CHECK(r.exit_code == 0);
  return r.out;
}

}  // namespace

TEST_CASE("a mission with a geodetic origin exports its tracks and plan as GeoJSON and CoT", "[geo]") {
  ServerProcess server(fresh_db("geo.db"));
  HttpClient c(server.port());
  json def = short_mission(30, 0);
  def["origin"] = kOrigin;
  const std::string id = create(c, def);
  CHECK(c.get("/api/v1/missions/" + id + "/definition").json().at("origin") == json({{"lat", 47.3769}, {"lon", 8.5417}, {"alt", 408.0}}));

  // Before any tick: the search area and clusters, no tracks; an empty plan.
  const auto empty = c.get("/api/v1/missions/" + id + "/tracks?format=geojson");
  REQUIRE(empty.status == 200);
  CHECK(empty.header("content-type") == "application/geo+json");
  const json no_plan = c.get("/api/v1/missions/" + id + "/plan?format=geojson").json();
  CHECK(no_plan.at("features").empty());

  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });

  const auto r = c.get("/api/v1/missions/" + id + "/tracks?format=geojson");
  REQUIRE(r.status == 200);
  const json fc = r.json();
  CHECK(fc.at("type") == "FeatureCollection");
  const json last = c.get("/api/v1/missions/" + id + "/ticks?from=29&to=29").json().at("ticks").at(0);
  std::size_t points = 0, areas = 0, clusters = 0;
  for (const auto& f : fc.at("features")) {
    const std::string role = f.at("properties").value("role", "");
    if (f.at("geometry").is_object() && f.at("geometry").at("type") == "Point") {
      ++points;
      const auto& ll = f.at("geometry").at("coordinates");
      CHECK(ll.at(0).get<double>() == Approx(8.5417).margin(0.05));  // lon first
      CHECK(ll.at(1).get<double>() == Approx(47.3769).margin(0.05));
    }
    areas += role == "search_area";
    clusters += role == "cluster";
  }
  CHECK(points == last.at("estimates").size() + 1);  // and the aircraft
  CHECK(areas == 1);
  CHECK(clusters == def.at("clusters").size());

  // GDAL reads it: a FeatureCollection with every feature, lon/lat near the origin.
  const auto file = scratch_dir() / "geo-tracks.geojson";
  std::ofstream(file) << r.body;
  REQUIRE(std::filesystem::exists("/usr/bin/ogrinfo"));  // Debian gdal-bin (scripts/setup.sh)
  const std::string info = ogrinfo("-ro -al -so " + file.string());
  std::smatch m;
  REQUIRE(std::regex_search(info, m, std::regex("Feature Count: ([0-9]+)")));
  CHECK(std::stoul(m[1]) == fc.at("features").size());
  const std::string all = ogrinfo("-ro -al " + file.string());
  CHECK(all.find("POINT (8.5") != std::string::npos);
  CHECK(all.find("POLYGON ((8.5") != std::string::npos);

  // A given tick, and CoT events: one per estimate with a stable uid.
  const json at10 = c.get("/api/v1/missions/" + id + "/tracks?format=geojson&t=10").json();
  CHECK(at10.at("type") == "FeatureCollection");
  const auto cot = c.get("/api/v1/missions/" + id + "/tracks?format=cot");
  REQUIRE(cot.status == 200);
  // One <event> document per line, not one XML document: not application/xml.
  CHECK(cot.header("content-type") == "application/vnd.unisat.cot-events; charset=utf-8");
  std::size_t events = 0;
  for (std::size_t at = 0; (at = cot.body.find("<event ", at)) != std::string::npos; ++at) ++events;
  CHECK(events == last.at("estimates").size() + 1);  // and the aircraft
  CHECK(cot.body.find("uid=\"unisat-" + id + "-agent-uav1\" type=\"a-f-A-M-F-Q\"") != std::string::npos);
  CHECK(cot.body.find("type=\"a-u-G\"") != std::string::npos);
  CHECK(cot.body.find("how=\"m-f\"") != std::string::npos);
  CHECK(cot.body.find("uid=\"unisat-" + id + "-") != std::string::npos);
  CHECK(cot.body.find("hae=\"9999999.0\"") != std::string::npos);
  CHECK(cot.body.find("<contact callsign=\"") != std::string::npos);

  // A stored tick's events carry the tick's own time, not the time of the request: the
  // mission's start (its first stored tick's time less that tick's t dt) plus t dt, and go
  // stale 5 s after it.
  const json bundle = c.get("/api/v1/missions/" + id + "/export").json();
  const json stored_def = c.get("/api/v1/missions/" + id + "/definition").json();
  const double dt_s = stored_def.at("motion").at("dt");
  const json& first = bundle.at("ticks").at(0);
  const std::int64_t start_ms =
      first.at("at_ms").get<std::int64_t>() - std::llround(first.at("t").get<double>() * dt_s * 1000.0);
  const auto cot10 = c.get("/api/v1/missions/" + id + "/tracks?format=cot&t=10");
  REQUIRE(cot10.status == 200);
  const std::int64_t t10_ms = start_ms + std::llround(10 * dt_s * 1000.0);
  const std::string time10 = unisat::api::iso8601_utc_ms(t10_ms);
  const std::string stale10 = unisat::api::iso8601_utc_ms(t10_ms + 5000);
  std::size_t events10 = 0;
  std::istringstream lines10(cot10.body);
  for (std::string line; std::getline(lines10, line);) {
    INFO(line);
    ++events10;
    CHECK(line.find(" time=\"" + time10 + "\" start=\"" + time10 + "\" stale=\"" + stale10 + "\"") != std::string::npos);
    CHECK(line.find("<contact callsign=\"" + stored_def.at("name").get<std::string>() + " ") != std::string::npos);
  }
  CHECK(events10 > 0);
  // Asked again later, the same tick's events are the same bytes.
  CHECK(c.get("/api/v1/missions/" + id + "/tracks?format=cot&t=10").body == cot10.body);

  const auto plan = c.get("/api/v1/missions/" + id + "/plan?format=geojson&t=10");
  REQUIRE(plan.status == 200);
  INFO(plan.body.substr(0, 400));
  const json plan_fc = plan.json();
  std::size_t lines = 0, chosen = 0;
  for (const auto& f : plan_fc.at("features")) {
    lines += f.at("geometry").at("type") == "LineString";
    chosen += f.at("properties").value("chosen", false);
  }
  CHECK(lines >= 13);  // the chosen path and every candidate
  CHECK(chosen == 1);

  // Wrong uses.
  CHECK(c.get("/api/v1/missions/" + id + "/plan?format=cot").status == 422);
  CHECK(c.get("/api/v1/missions/" + id + "/tracks?format=kml").status == 422);
  CHECK(c.get("/api/v1/missions/" + id + "/tracks?t=3").status == 422);
  CHECK(c.get("/api/v1/missions/" + id + "/tracks?format=geojson&t=999").status == 404);
  CHECK(c.get("/api/v1/missions/" + id + "/tracks?format=json").status == 200);
  const std::string plain = create(c, short_mission(5, 0));
  const auto no_origin = c.get("/api/v1/missions/" + plain + "/tracks?format=geojson");
  CHECK(no_origin.status == 409);
  CHECK(no_origin.body.find("origin") != std::string::npos);
  json bad = short_mission(5, 0);
  bad["origin"] = {{"lat", 91}, {"lon", 0}};
  const auto refused = c.post("/api/v1/missions", bad.dump());
  CHECK(refused.status == 422);
  CHECK(refused.json().at("pointer") == "/origin/lat");
}

TEST_CASE("a mission's search area from a GeoJSON polygon: flown inside, exported back", "[geo]") {
  ServerProcess server(fresh_db("geo-area.db"));
  HttpClient c(server.port());
  // A triangle of lon/lat near Zurich (about 1.5 km a side), as a FeatureCollection from a GIS.
  const json ring = json::array({{8.5400, 47.3700}, {8.5600, 47.3700}, {8.5500, 47.3830}, {8.5400, 47.3700}});
  json def = short_mission(40, 0);
  def.erase("workspace");
  def["agent"].erase("start");
  def["clusters"] = json::array({def["clusters"][0]});
  def["clusters"][0]["spatial"] = {{"type", "gaussian"}, {"mean", {750, 400}}, {"cov", {{1e4, 0}, {0, 1e4}}}};
  def["search_area"] = {{"type", "FeatureCollection"},
                        {"features", {{{"type", "Feature"}, {"properties", json::object()},
                                       {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}}}}};
  const std::string id = create(c, def);
  const json stored = c.get("/api/v1/missions/" + id + "/definition").json();
  INFO(stored.dump().substr(0, 600));
  CHECK_FALSE(stored.contains("search_area"));
  REQUIRE(stored.at("workspace").at("boundary").size() == 3);
  // The south-west corner of the area in its tangent plane: the south edge, a parallel, bows
  // about 0.2 m south of the plane's east axis over 1.5 km.
  CHECK(stored.at("origin").at("lat").get<double>() == Approx(47.37).margin(1e-5));
  CHECK(stored.at("origin").at("lon").get<double>() == Approx(8.54).margin(1e-9));
  CHECK(stored.at("workspace").at("width").get<double>() == Approx(1508).margin(5));  // 0.02 deg of lon

  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });
  // The agent never left the triangle (its edges, in local metres, from the stored boundary).
  const json b = stored.at("workspace").at("boundary");
  auto inside = [&](double x, double y) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double ax = b[i][0], ay = b[i][1], bx = b[(i + 1) % 3][0], by = b[(i + 1) % 3][1];
      if ((bx - ax) * (y - ay) - (by - ay) * (x - ax) < -1e-6) return false;  // counter-clockwise
    }
    return true;
  };
  const json ticks = c.get("/api/v1/missions/" + id + "/ticks?from=0&to=39").json().at("ticks");
  REQUIRE(ticks.size() == 40);
  for (const json& t : ticks) {
    INFO("tick " << t.at("t"));
    CHECK(inside(t.at("agent").at("x"), t.at("agent").at("y")));
  }

  // The export gives the same polygon back in lon/lat, to a millimetre (1e-8 degrees).
  const json fc = c.get("/api/v1/missions/" + id + "/tracks?format=geojson").json();
  std::size_t areas = 0;
  for (const auto& f : fc.at("features")) {
    if (f.at("properties").value("role", "") != "search_area") continue;
    ++areas;
    const json& back = f.at("geometry").at("coordinates").at(0);
    REQUIRE(back.size() == 4);
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK(back[i][0].get<double>() == Approx(ring[i][0].get<double>()).margin(1e-8));
      CHECK(back[i][1].get<double>() == Approx(ring[i][1].get<double>()).margin(1e-8));
    }
  }
  CHECK(areas == 1);

  // Refused: a hole, with the pointer into the request.
  json holed = def;
  holed["search_area"]["features"][0]["geometry"]["coordinates"].push_back(ring);
  const auto r = c.post("/api/v1/missions", holed.dump());
  CHECK(r.status == 422);
  CHECK(r.json().at("pointer") == "/search_area/features/0/geometry/coordinates/1");
}
