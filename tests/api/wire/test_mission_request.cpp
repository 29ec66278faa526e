// POST /missions bodies: the two forms, the server fields, and errors with pointers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "api/formats/geodetic.h"
#include "api/wire/mission_request.h"
#include "engine/models/workspace.h"

using nlohmann::json;
using namespace unisat;
using namespace unisat::api;

namespace {

json base() {
  std::ifstream f(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  return json::parse(f);
}

ParamError error_of(const json& j) {
  auto r = mission_request_from_json(j);
  REQUIRE(std::holds_alternative<ParamError>(r));
  return std::get<ParamError>(r);
}

MissionRequest ok(const json& j) {
  auto r = mission_request_from_json(j);
  if (auto* e = std::get_if<ParamError>(&r)) FAIL(e->field << ": " << e->reason);
  return std::get<MissionRequest>(r);
}

}  // namespace

TEST_CASE("a built-in scenario by name, with the server's fields", "[mission_request]") {
  const auto r = ok({{"scenario", "bimodal"}, {"seed", 3}, {"planner", "multiobjective"}, {"speed", 0}});
  CHECK(r.scenario_name == "bimodal");
  CHECK(r.source == MissionSource::Simulated);
  CHECK(r.planner == "multiobjective");
  CHECK(r.seed == 3);
  CHECK(r.speed == 0.0);
  CHECK(r.scenario.random_start);  // the paper's scenarios start the agent at random
  CHECK(error_of({{"scenario", "nowhere"}}).field == "/scenario");
  CHECK(error_of({{"scenario", "base"}, {"source", "live"}}).field == "/source");
  CHECK(error_of({{"scenario", "base"}, {"workspace", json::object()}}).field == "/workspace");
}

TEST_CASE("a definition of one's own: defaults, live source and its restrictions", "[mission_request]") {
  const auto r = ok(base());
  CHECK(r.source == MissionSource::Simulated);
  CHECK(r.planner == "unisat");
  CHECK(r.seed == 1);
  CHECK(r.speed == 10.0);
  CHECK_FALSE(r.scenario.random_start);  // agent.start is used
  CHECK(r.planner_params.horizon == PlannerParams{}.horizon);

  json live = base();
  live["source"] = "live";
  CHECK(ok(live).source == MissionSource::Live);
  live["truth"] = {{"clusters", live["clusters"]}};
  CHECK(error_of(live).field == "/truth");

  json j = base();
  j["planner_params"] = {{"horizon", 20}, {"sample_interval", 5}};
  const auto p = ok(j);
  CHECK(p.planner_params.horizon == 20);
  CHECK(p.planner_params.sample_interval == 5);
  j["planner_params"] = {{"horizon", 0}};
  CHECK(error_of(j).field == "/planner_params/horizon");
  j = base();
  j["planner_params"] = {{"threads", 4}};
  CHECK(error_of(j).field == "/planner_params/threads");
}

TEST_CASE("server fields are checked with their pointers", "[mission_request]") {
  auto with = [](const char* k, json v) {
    json j = base();
    j[k] = std::move(v);
    return j;
  };
  CHECK(error_of(with("seed", -1)).field == "/seed");
  CHECK(error_of(with("seed", 1.5)).field == "/seed");
  CHECK(error_of(with("seed", "7")).field == "/seed");
  CHECK(error_of(with("speed", 5000)).field == "/speed");
  CHECK(error_of(with("speed", -1)).field == "/speed");
  CHECK(error_of(with("planner", "greedy")).field == "/planner");
  CHECK(error_of(with("source", "radio")).field == "/source");
  CHECK(error_of(with("sensor", {{"p_d", 2.0}})).field == "/sensor/p_d");
  CHECK(error_of(json::array()).field == "");
  CHECK(ok(with("seed", 9007199254740992.0)).seed == 9007199254740992ull);
}

TEST_CASE("the stored definition reads back as the same request", "[mission_request]") {
  for (const json& j : {json{{"scenario", "random"}, {"seed", 5}},
                        [] { json b = base(); b["source"] = "live"; b["seed"] = 8; b["speed"] = 2.5; return b; }(),
                        base()}) {
    const auto r = ok(j);
    const json stored = mission_request_to_json(r);
    const auto back = ok(stored);
    CHECK(mission_request_to_json(back) == stored);
    CHECK(back.scenario_name == r.scenario_name);
    CHECK(back.seed == r.seed);
    CHECK(back.source == r.source);
    CHECK(back.scenario.random_start == r.scenario.random_start);
    CHECK(static_cast<bool>(back.scenario.random_clusters) == static_cast<bool>(r.scenario.random_clusters));
  }
}

namespace {

/// An L-shaped search area 1000 m x 1100 m with its south-west corner at `o`, as GeoJSON.
const std::vector<Vec2> kL{{0, 0}, {1000, 0}, {1000, 400}, {400, 400}, {400, 1100}, {0, 1100}};
json l_area(const GeoOrigin& o) {
  const EnuFrame f(o);
  json ring = json::array();
  for (const Vec2& p : kL) {
    const GeoPoint g = f.from_plane(p);
    ring.push_back({g.lon, g.lat});
  }
  ring.push_back(ring.front());
  return {{"type", "Feature"}, {"properties", {{"name", "L"}}},
          {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}};
}

json without_workspace() {
  json b = base();
  b.erase("workspace");
  b["agent"].erase("start");
  b["clusters"] = json::array({b["clusters"][2]});  // (250, 300): inside the L
  return b;
}

}  // namespace

TEST_CASE("a GeoJSON search area becomes the workspace's boundary", "[mission_request]") {
  const GeoOrigin o{47.3769, 8.5417, 0.0};
  SECTION("about the origin given") {
    json j = without_workspace();
    j["origin"] = {{"lat", o.lat}, {"lon", o.lon}};
    j["search_area"] = l_area(GeoOrigin{o.lat, o.lon, 0.0});
    const auto r = ok(j);
    const Workspace& ws = r.scenario.mission.workspace;
    REQUIRE(ws.boundary_m.size() == kL.size());
    for (std::size_t i = 0; i < kL.size(); ++i) CHECK((ws.boundary_m[i] - kL[i]).norm() < 1e-3);
    CHECK(std::abs(ws.width_m - 1000.0) < 1e-3);  // the area's extent
    CHECK(std::abs(ws.height_m - 1100.0) < 1e-3);
    // The start: the bounding box's centre (500, 550) is in the L's notch; the nearest point of
    // the area is (400, 550).
    CHECK((r.scenario.mission.agents[0].start_m - Vec2(400, 550)).norm() < 1e-3);
    REQUIRE(r.origin);
    CHECK(r.origin->lat == o.lat);
  }
  SECTION("about its south-west corner when no origin is given") {
    json j = without_workspace();
    j["search_area"] = l_area(o);
    const auto r = ok(j);
    REQUIRE(r.origin);
    CHECK(std::abs(r.origin->lat - o.lat) < 1e-9);  // 0.1 mm
    CHECK(std::abs(r.origin->lon - o.lon) < 1e-9);
    const Workspace& ws = r.scenario.mission.workspace;
    double min_x = 1e9, min_y = 1e9;
    for (std::size_t i = 0; i < kL.size(); ++i) {
      CHECK((ws.boundary_m[i] - kL[i]).norm() < 1e-3);
      min_x = std::min(min_x, ws.boundary_m[i].x());
      min_y = std::min(min_y, ws.boundary_m[i].y());
    }
    CHECK(min_x == 0.0);
    CHECK(min_y == 0.0);
    // Stored as the boundary and the origin; reads back as the same request.
    const json stored = mission_request_to_json(r);
    CHECK_FALSE(stored.contains("search_area"));
    CHECK(stored["workspace"]["boundary"].size() == kL.size());
    CHECK(mission_request_to_json(ok(stored)) == stored);
  }
  SECTION("a given workspace size is kept when the area fits in it") {
    json j = without_workspace();
    j["workspace"] = {{"width", 1200}, {"height", 1300}};
    j["search_area"] = l_area(o);
    CHECK(ok(j).scenario.mission.workspace.width_m == 1200.0);
  }
}

TEST_CASE("a search area that does not fit is refused with its pointer", "[mission_request]") {
  const GeoOrigin o{47.3769, 8.5417, 0.0};
  json j = without_workspace();
  j["search_area"] = l_area(o);
  {
    json k = j;
    k["workspace"] = {{"width", 900}};
    const ParamError e = error_of(k);
    CHECK(e.field == "/search_area");
    CHECK_THAT(e.reason, Catch::Contains("beyond /workspace/width"));
  }
  {
    json k = j;
    k["origin"] = {{"lat", o.lat}, {"lon", o.lon + 0.001}};  // 76 m east of the area's west side
    const ParamError e = error_of(k);
    CHECK(e.field == "/search_area");
    CHECK_THAT(e.reason, Catch::Contains("south or west of /origin"));
  }
  {
    json k = j;
    k["workspace"] = {{"boundary", {{0, 0}, {10, 0}, {0, 10}}}};
    CHECK_THAT(error_of(k).reason, Catch::Contains("cannot be given with /workspace/boundary"));
  }
  {
    json k = j;
    k["search_area"]["geometry"]["coordinates"].push_back(k["search_area"]["geometry"]["coordinates"][0]);
    CHECK(error_of(k).field == "/search_area/geometry/coordinates/1");
  }
  {
    json k = j;
    auto& ring = k["search_area"]["geometry"]["coordinates"][0];
    std::swap(ring[1], ring[2]);  // a bow tie
    CHECK(error_of(k).field == "/search_area/geometry/coordinates/0/0");
  }
  {
    json k = j;
    k["agent"]["start"] = {900, 900};  // in the notch
    CHECK(error_of(k).field == "/agent/start");
  }
  // Not with a built-in scenario.
  CHECK(error_of({{"scenario", "base"}, {"search_area", j["search_area"]}}).field == "/search_area");
}
