// The plan as autopilot files (api/formats/plan_files.h): a QGroundControl .plan and the QGC WPL 110
// text, from the same geodetic conversion as GeoJSON. Their waypoints go back to the plan's
// local metres within 1 cm; the .plan has the documented structure (file type, version, items
// with command 16 and frame 3); the WPL parses line by line with 12 tab-separated fields; and
// the server answers them at GET .../plan?format=qgc|wpl (409 without an origin, 422 bad alt).
#include <catch2/catch.hpp>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "api/formats/geodetic.h"
#include "api/formats/plan_files.h"
#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::api;
using namespace unisat::test;

namespace {

/// A plan as a stored tick holds it: from, then waypoints up to ~2 km away.
json sample_plan() {
  json wp = json::array();
  for (int i = 1; i <= 12; ++i) wp.push_back(json::array({37.5 * i + 0.123, 1999.0 - 91.25 * i}));
  return {{"planned_at", 4}, {"from", json::array({12.5, -7.25})}, {"waypoints", wp}, {"best", 3},
          {"action_name", "heading 30"}, {"candidates", json::array()}};
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

void check_near(const EnuFrame& frame, double lat, double lon, const json& xy) {
  const auto back = frame.to_plane(lat, lon);
  CHECK(std::hypot(back.x() - xy.at(0).get<double>(), back.y() - xy.at(1).get<double>()) < 0.01);
}

}  // namespace

TEST_CASE("a .plan has QGroundControl's structure and its waypoints round-trip within 1 cm", "[plan]") {
  for (const GeoOrigin origin : {GeoOrigin{47.3769, 8.5417, 408.0}, GeoOrigin{0.0, -179.99, 0.0},
                                 GeoOrigin{-33.9, 151.2, 20.0}, GeoOrigin{78.2, 15.6, 5.0}}) {
    INFO("origin " << origin.lat << ", " << origin.lon);
    const json plan = sample_plan();
    const json f = json::parse(qgc_plan(origin, plan, 60.0, 8.0).dump());
    CHECK(f.at("fileType") == "Plan");
    CHECK(f.at("version") == 1);
    CHECK(f.at("groundStation") == "QGroundControl");
    CHECK(f.at("geoFence").at("version") == 2);
    CHECK(f.at("rallyPoints").at("version") == 2);
    const json& m = f.at("mission");
    CHECK(m.at("version") == 2);
    CHECK(m.at("cruiseSpeed") == 8.0);
    REQUIRE(m.at("plannedHomePosition").size() == 3);
    CHECK(m.at("plannedHomePosition").at(2) == origin.alt);
    const json& items = m.at("items");
    REQUIRE(items.size() == plan.at("waypoints").size() + 1);
    const EnuFrame frame(origin);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const json& it = items[i];
      CHECK(it.at("type") == "SimpleItem");
      CHECK(it.at("command") == (i == 0 ? kMavCmdNavTakeoff : kMavCmdNavWaypoint));
      CHECK((it.at("frame") == 3 || it.at("frame") == 6));
      CHECK(it.at("doJumpId") == i + 1);
      CHECK(it.at("autoContinue") == true);
      REQUIRE(it.at("params").size() == 7);
      CHECK(it.at("params").at(6) == 60.0);
      CHECK(it.at("Altitude") == 60.0);
      const json& xy = i == 0 ? plan.at("from") : plan.at("waypoints").at(i - 1);
      check_near(frame, it.at("params").at(4).get<double>(), it.at("params").at(5).get<double>(), xy);
    }
    const json& home = m.at("plannedHomePosition");
    check_near(frame, home.at(0).get<double>(), home.at(1).get<double>(), plan.at("from"));
  }
}

TEST_CASE("a QGC WPL 110 file parses line by line with 12 fields and round-trips within 1 cm", "[plan]") {
  const GeoOrigin origin{47.3769, 8.5417, 408.0};
  const json plan = sample_plan();
  const std::string text = wpl_plan(origin, plan, 45.5);
  auto lines = split(text, '\n');
  REQUIRE(lines.back().empty());  // the last line ends in a newline
  lines.pop_back();
  REQUIRE(lines.size() == plan.at("waypoints").size() + 3);
  for (auto& l : lines) {
    REQUIRE(!l.empty());
    CHECK(l.back() == '\r');
    l.pop_back();
  }
  CHECK(lines[0] == "QGC WPL 110");
  const EnuFrame frame(origin);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    INFO(lines[i]);
    const auto f = split(lines[i], '\t');
    REQUIRE(f.size() == 12);
    std::vector<double> v;
    for (const auto& s : f) {
      std::size_t used = 0;
      v.push_back(std::stod(s, &used));
      CHECK(used == s.size());
    }
    CHECK(v[0] == static_cast<double>(i - 1));          // index
    CHECK(v[1] == (i == 1 ? 1.0 : 0.0));                 // current: the home line
    CHECK(v[2] == (i == 1 ? 0.0 : 3.0));                 // frame: home absolute, then relative
    CHECK(v[3] == (i == 2 ? 22.0 : 16.0));               // takeoff, then waypoints
    CHECK(v[10] == (i == 1 ? 408.0 : 45.5));             // altitude
    CHECK(v[11] == 1.0);                                 // autocontinue
    const json& xy = i <= 2 ? plan.at("from") : plan.at("waypoints").at(i - 3);
    check_near(frame, v[8], v[9], xy);
  }
}

TEST_CASE("the server answers the plan as .plan and WPL files", "[plan][server]") {
  ServerProcess server(fresh_db("plan-files.db"));
  HttpClient c(server.port());
  json def = short_mission(8, 0);
  def["origin"] = {{"lat", 47.3769}, {"lon", 8.5417}, {"alt", 30.0}};
  const std::string id = create(c, def);
  const std::string base = "/api/v1/missions/" + id + "/plan";
  CHECK(c.get(base + "?format=qgc").status == 409);  // no plan before the first tick
  REQUIRE(c.post("/api/v1/missions/" + id + "/start", "").status == 200);
  wait_for(c, id, [](const json& m) { return in_state(m, "finished"); });

  const json tick = c.get("/api/v1/missions/" + id + "/ticks?from=7&to=7").json().at("ticks").at(0);
  const json& plan = tick.at("plan");
  const EnuFrame frame(GeoOrigin{47.3769, 8.5417, 30.0});

  const auto q = c.get(base + "?format=qgc&t=7&alt=80");
  REQUIRE(q.status == 200);
  CHECK(q.header("content-type") == "application/json");
  CHECK(q.header("content-disposition") == "attachment; filename=\"" + id + ".plan\"");
  const json items = q.json().at("mission").at("items");
  REQUIRE(items.size() == plan.at("waypoints").size() + 1);
  for (std::size_t i = 1; i < items.size(); ++i) {
    CHECK(items[i].at("params").at(6) == 80.0);
    check_near(frame, items[i].at("params").at(4).get<double>(), items[i].at("params").at(5).get<double>(),
               plan.at("waypoints").at(i - 1));
  }
  // Without ?alt, the origin's alt.
  CHECK(c.get(base + "?format=qgc&t=7").json().at("mission").at("items").at(1).at("Altitude") == 30.0);

  const auto w = c.get(base + "?format=wpl&t=7&alt=80");
  REQUIRE(w.status == 200);
  CHECK(w.header("content-type") == "text/plain; charset=utf-8");
  CHECK(w.body.rfind("QGC WPL 110\r\n", 0) == 0);
  CHECK(w.header("content-disposition") == "attachment; filename=\"" + id + ".waypoints\"");

  CHECK(c.get(base + "?format=qgc&alt=0").status == 422);
  CHECK(c.get(base + "?format=qgc&alt=high").json().at("pointer") == "?alt");
  CHECK(c.get(base + "?format=geojson&alt=50").status == 422);
  CHECK(c.get(base + "?alt=50").status == 422);
  CHECK(c.get(base + "?format=kml").status == 422);

  // No origin: 409 as GeoJSON; an origin at alt 0 and no ?alt: 422 naming ?alt.
  const std::string plain = create(c, short_mission(3, 0));
  CHECK(c.get("/api/v1/missions/" + plain + "/plan?format=wpl").status == 409);
  json ground = short_mission(3, 0);
  ground["origin"] = {{"lat", 47.3769}, {"lon", 8.5417}};
  const std::string g = create(c, ground);
  REQUIRE(c.post("/api/v1/missions/" + g + "/start", "").status == 200);
  wait_for(c, g, [](const json& m) { return in_state(m, "finished"); });
  const auto at_ground = c.get("/api/v1/missions/" + g + "/plan?format=qgc");
  CHECK(at_ground.status == 422);
  CHECK(at_ground.json().at("pointer") == "?alt");
  CHECK(c.get("/api/v1/missions/" + g + "/plan?format=qgc&alt=25").status == 200);
}
