// A live mission's autopilot links, below the bridge: the wire formats (api/wire/autopilot_json.h:
// link URLs, the definition's "autopilots", an operator's change, the bridge's report, a pose
// without a scan) with the field and the reason of each refusal, the board that keeps their
// state (server/runtime/autopilot_board.h: link states, the bridge's silence, poses and lost
// links added to a team's tick, the plan in WGS84 for the bridge), and `unisat sense`, the
// detector the bridge's end-to-end tests fly with.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <sstream>

#include "api/formats/geodetic.h"
#include "api/wire/autopilot_json.h"
#include "api/wire/mission_request.h"
#include "server/runtime/autopilot_board.h"
#include "tests/support/cli_runner.h"

using namespace unisat;
using namespace unisat::api;
using nlohmann::json;

namespace {

MissionRequest live_team(json extra = json::object()) {
  json def = json::parse(test::slurp(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json"));
  def.erase("agent");
  def["agents"] = {{{"name", "alpha"}, {"start", {300, 400}}, {"speed", 10}, {"headings", 12}},
                   {{"name", "bravo"}, {"start", {900, 850}}, {"speed", 10}, {"headings", 12}}};
  def["source"] = "live";
  def["origin"] = {{"lat", 47.3769}, {"lon", 8.5417}, {"alt", 408}};
  def.update(extra);
  auto r = mission_request_from_json(def);
  if (auto* e = std::get_if<ParamError>(&r)) FAIL(e->field + " " + e->reason);
  return std::get<MissionRequest>(r);
}

Scan test_scan(int agent) {
  Scan s;
  s.agent = agent;
  return s;
}

ParamError request_error(json def) {
  auto r = mission_request_from_json(def);
  REQUIRE(std::holds_alternative<ParamError>(r));
  return std::get<ParamError>(r);
}

}  // namespace

TEST_CASE("link URLs: the kinds QGroundControl and mavlink-router offer, and why others are refused", "[autopilot]") {
  for (const char* ok : {"udpin://0.0.0.0:14550", "udpin://127.0.0.1:0", "udpout://10.0.0.2:14540", "tcp://localhost:5760",
                         "tcpout://192.168.1.10:5760", "tcpin://[::1]:5760", "serial:///dev/ttyACM0:57600",
                         "serial:///dev/serial/by-id/usb-Holybro-if00:921600"})
    CHECK_FALSE(link_url_error(ok));
  CHECK(*link_url_error("udp://1.2.3.4:14550") ==
        "'udp://1.2.3.4:14550': a link is udpin://HOST:PORT, udpout://HOST:PORT, tcpout://HOST:PORT, "
        "tcpin://HOST:PORT or serial:///dev/NAME:BAUD");
  CHECK(*link_url_error("udpout://127.0.0.1:0") == "port 0 is not in 1..65535");
  CHECK(*link_url_error("udpin://0.0.0.0:70000") == "port 70000 is not in 0..65535 (0: any free port)");
  CHECK(link_url_error("serial:///dev/ttyUSB0:1234")->find("baud 1234 is not one of") == 0);
  CHECK(link_url_error("serial:///etc/passwd:57600").has_value());
}

TEST_CASE("the definition's autopilots: live missions with an origin, one link per aircraft", "[autopilot]") {
  const MissionRequest r = live_team({{"autopilots", {{{"agent", "bravo"}, {"link", "udpin://0.0.0.0:14551"}, {"alt", 80}},
                                                      {{"agent", "alpha"}, {"link", "tcp://127.0.0.1:5760"}}}}});
  REQUIRE(r.autopilots.size() == 2);
  CHECK(r.autopilots[0].agent == 1);
  CHECK(*r.autopilots[0].alt_m == 80);
  CHECK_FALSE(r.autopilots[1].alt_m);
  // Stored with the definition and read back the same.
  const json stored = mission_request_to_json(r);
  CHECK(stored.at("autopilots") == json::parse(R"([{"agent": "bravo", "link": "udpin://0.0.0.0:14551", "alt": 80},
                                                   {"agent": "alpha", "link": "tcp://127.0.0.1:5760"}])"));
  auto again = mission_request_from_json(stored);
  REQUIRE(std::holds_alternative<MissionRequest>(again));
  CHECK(mission_request_to_json(std::get<MissionRequest>(again)) == stored);

  json def = mission_request_to_json(r);
  const auto with = [&](json a) {
    json d = def;
    d["autopilots"] = std::move(a);
    return d;
  };
  CHECK(request_error(with(json::parse(R"([{"link": "udpin://0.0.0.0:1"}])"))).field == "/autopilots/0/agent");
  CHECK(request_error(with(json::parse(R"([{"agent": "charlie", "link": "udpin://0.0.0.0:1"}])"))).reason ==
        "is no agent of the mission (its agents: alpha, bravo)");
  const ParamError twice = request_error(with(json::parse(
      R"([{"agent": "alpha", "link": "udpin://0.0.0.0:1"}, {"agent": "alpha", "link": "udpin://0.0.0.0:2"}])")));
  CHECK(twice.field == "/autopilots/1/agent");
  CHECK(request_error(with(json::parse(R"([{"agent": "alpha", "link": "udp://x:1"}])"))).field == "/autopilots/0/link");
  CHECK(request_error(with(json::parse(R"([{"agent": "alpha", "link": "udpin://0.0.0.0:1", "alt": 0}])"))).reason ==
        "must be in (0, 10000] metres above home");
  CHECK(request_error(with(json::parse(R"([{"agent": "alpha", "link": "udpin://0.0.0.0:1", "baud": 1}])"))).field ==
        "/autopilots/0/baud");
  json no_origin = with(json::parse(R"([{"agent": "alpha", "link": "udpin://0.0.0.0:1"}])"));
  no_origin.erase("origin");
  CHECK(request_error(no_origin).reason == "needs the mission's origin: an autopilot flies latitude and longitude");
  json simulated = with(json::parse(R"([{"agent": "alpha", "link": "udpin://0.0.0.0:1"}])"));
  simulated["source"] = "simulated";
  CHECK(request_error(simulated).field == "/autopilots");
}

TEST_CASE("an operator's change, the bridge's report and a pose: what is taken and what is refused", "[autopilot]") {
  const auto change = [](const char* text) { return autopilot_change_from_json(json::parse(text)); };
  auto c = change(R"({"follow": true})");
  REQUIRE(std::holds_alternative<AutopilotChange>(c));
  CHECK(*std::get<AutopilotChange>(c).follow);
  c = change(R"({"link": null})");
  REQUIRE(std::holds_alternative<AutopilotChange>(c));
  CHECK(std::get<AutopilotChange>(c).link.has_value());
  CHECK_FALSE(std::get<AutopilotChange>(c).link->has_value());
  CHECK(std::get<ParamError>(change("{}")).reason == "must change at least one of link, alt and follow");
  CHECK(std::get<ParamError>(change(R"({"follow": 1})")).field == "/follow");
  CHECK(std::get<ParamError>(change(R"({"arm": true})")).field == "/arm");

  const auto report = [](const char* text) { return autopilot_report_from_json(json::parse(text)); };
  auto r = report(R"({"link": "up", "vehicle": {"system": 1, "component": 1, "autopilot": "px4", "type": 2,
                     "mode": "Mission", "mission_mode": true, "armed": false},
                     "upload": {"planned_at": 10, "items": 4, "state": "failed", "error": "MAV_MISSION_DENIED"}})");
  REQUIRE(std::holds_alternative<json>(r));
  CHECK(std::get<json>(r).at("upload").at("error") == "MAV_MISSION_DENIED");
  CHECK(std::get<ParamError>(report(R"({"link": "down"})")).reason == "must be one of \"waiting\", \"up\", \"lost\"");
  CHECK(std::get<ParamError>(report(R"({"link": "up", "upload": {"planned_at": 1, "items": 1, "state": "failed"}})")).field ==
        "/upload/error");
  CHECK(std::get<ParamError>(report(R"({"link": "up", "vehicle": {"system": 300}})")).field == "/vehicle/system");

  const MissionRequest m = live_team();
  const auto pose = [&](const char* text, std::optional<GeoOrigin> origin) {
    return pose_from_json(json::parse(text), m.scenario.mission, origin);
  };
  // lat/lon through the origin: the tangent plane's metres (api/formats/geodetic.h), as exports use.
  const GeoPoint at = EnuFrame(*m.origin).from_plane(Vec2(250, -40));
  json body{{"agent", "bravo"}, {"position", {{"lat", at.lat}, {"lon", at.lon}, {"alt", 470}}}, {"heading", 90}};
  auto p = pose_from_json(body, m.scenario.mission, m.origin);
  REQUIRE(std::holds_alternative<PoseReport>(p));
  CHECK(std::get<PoseReport>(p).agent == 1);
  CHECK(std::get<PoseReport>(p).pose_m.x() == Approx(250).margin(1e-6));
  CHECK(std::get<PoseReport>(p).pose_m.y() == Approx(-40).margin(1e-6));
  CHECK(*std::get<PoseReport>(p).heading_deg == 90);
  CHECK(std::get<ParamError>(pose(R"({"position": {"lat": 47, "lon": 8}})", m.origin)).reason ==
        "is required: the mission flies a team");
  CHECK(std::get<ParamError>(pose(R"({"agent": "alpha", "position": {"lat": 47, "lon": 8}})", std::nullopt)).field == "/position");
  CHECK(std::get<ParamError>(pose(R"({"agent": "alpha", "position": {"lat": 47.3769, "lon": 10}})", m.origin)).reason ==
        "is more than 100 km from the mission's origin");
  CHECK(std::get<ParamError>(pose(R"({"agent": "alpha", "pose": {"x": 1, "y": 2}, "heading": 360})", m.origin)).field ==
        "/heading");
  CHECK(std::get<ParamError>(pose(R"({"agent": "alpha", "pose": {"x": 1, "y": 2}, "position": {"lat": 0, "lon": 0}})", m.origin))
            .reason == "give position (lat, lon) or pose (x, y): one of them");
}

TEST_CASE("the autopilot board: link states, the bridge's silence, poses and lost links in a team's tick, the plan in WGS84",
          "[autopilot]") {
  const MissionRequest req = live_team({{"autopilots", {{{"agent", "alpha"}, {"link", "udpin://0.0.0.0:14550"}, {"alt", 60}},
                                                        {{"agent", "bravo"}, {"link", "udpin://0.0.0.0:14551"}}}}});
  server::AutopilotBoard board(req);
  const auto state = [&](std::int64_t now, int i) { return board.view(now).at("aircraft").at(i).at("state").get<std::string>(); };
  CHECK(state(0, 0) == "waiting");
  // Follow needs a link; a report on an aircraft of no link is refused.
  AutopilotChange off;
  off.link = std::optional<std::string>();
  REQUIRE(std::holds_alternative<json>(board.change("bravo", off, 0)));
  AutopilotChange follow;
  follow.follow = true;
  CHECK(std::get<ApiError>(board.change("bravo", follow, 0)).status == 409);
  CHECK(std::get<ApiError>(board.report("bravo", json{{"link", "up"}}, 0)).status == 409);
  CHECK(std::get<ApiError>(board.change("charlie", follow, 0)).status == 404);
  CHECK(std::get<json>(board.change("alpha", follow, 0)).at("follow") == true);

  REQUIRE(std::holds_alternative<json>(board.report("alpha", json{{"link", "up"}}, 1000)));
  CHECK(state(1000, 0) == "up");
  CHECK(state(1000, 1) == "none");
  // A bridge that said "up" and then nothing for kBridgeTimeout: lost.
  const std::int64_t silent = 1000 + server::AutopilotBoard::kBridgeTimeout.count() + 1;
  CHECK(state(silent, 0) == "lost");
  CHECK(board.view(silent).at("aircraft").at(0).at("bridge_silent") == true);
  REQUIRE(std::holds_alternative<json>(board.report("alpha", json{{"link", "lost"}}, silent)));

  // A tick of bravo alone: alpha's fresh pose and its lost link join it; used, the pose is not
  // added again.
  PoseReport p;
  p.agent = 0;
  p.pose_m = Vec2(310, 420);
  board.pose(p, silent);
  TeamScan ts{20, {test_scan(1)}};
  board.complete(ts, silent);
  REQUIRE(ts.poses.size() == 1);
  CHECK(ts.poses[0].agent == 0);
  CHECK(ts.poses[0].agent_m == Vec2(310, 420));
  CHECK(ts.link_lost == std::vector<int>{0});
  board.used(ts);
  TeamScan next{21, {test_scan(1)}};
  board.complete(next, silent);
  CHECK(next.poses.empty());
  CHECK(next.link_lost == std::vector<int>{0});
  // Its own scan holds its pose: none added.
  board.pose(p, silent);
  TeamScan both{22, {test_scan(0), test_scan(1)}};
  board.complete(both, silent);
  CHECK(both.poses.empty());

  // The plan in force for the bridge: the tick's waypoints in WGS84 at the aircraft's alt.
  const json tick = json::parse(R"({"t": 20, "agents": [
      {"name": "alpha", "plan": {"planned_at": 20, "from": [300, 400], "waypoints": [[400, 400], [500, 400]]}},
      {"name": "bravo", "plan": {"planned_at": 20, "from": [900, 850], "waypoints": []}}]})");
  board.set_plans(tick);
  const json v = board.view(silent);
  const json& plan = v.at("aircraft").at(0).at("plan");
  CHECK(plan.at("planned_at") == 20);
  CHECK(plan.at("alt") == 60);
  REQUIRE(plan.at("waypoints").size() == 2);
  const EnuFrame frame(*req.origin);
  const Vec2 back = frame.to_plane(plan["waypoints"][1]["lat"].get<double>(), plan["waypoints"][1]["lon"].get<double>());
  CHECK((back - Vec2(500, 400)).norm() < 0.001);
  // bravo has no link, and its stay plan would be its `from`; its alt is the origin's.
  const json& stay = v.at("aircraft").at(1).at("plan");
  CHECK(stay.at("alt") == 408);
  REQUIRE(stay.at("waypoints").size() == 1);
}

TEST_CASE("unisat sense: the same world as unisat simulate of the seed, sensed from where it is told", "[autopilot][cli]") {
  // Posed where `unisat simulate` flies (its first steps with a fixed start), the detector gives
  // the simulation's own scans: the same truth and sensor streams.
  const std::string src = UNISAT_SOURCE_DIR;
  json scen = json::parse(test::slurp(src + "/data/scenarios/base.json"));
  scen["random_start"] = false;
  scen["duration"] = 12;
  scen["survival"] = 0.9;  // objects die on the way: the survival draws must be the simulation's too
  const auto file = test::write_scratch("sense-base.json", scen.dump());
  const auto sim = test::run_cli("simulate --scenario " + file.string() + " --planner unisat --seed 5");
  REQUIRE(sim.exit_code == 0);
  std::istringstream lines(sim.out);
  std::string line, input;
  std::vector<json> steps;
  while (std::getline(lines, line))
    if (json j = json::parse(line); !j.contains("summary")) steps.push_back(j);
  REQUIRE(steps.size() == 12);
  for (const json& s : steps)
    input += json{{"t", s.at("t")}, {"agent", s.at("agent")}}.dump() + "\n";
  const auto poses = test::write_scratch("sense-poses.jsonl", input);
  // (a subshell: its own stdin redirection wins over run_command's </dev/null)
  const std::string bin = UNISAT_BINARY;
  const auto sensed = test::run_command("(" + bin + " sense --scenario " + file.string() + " --seed 5 < " + poses.string() + ")");
  INFO(sensed.err);
  REQUIRE(sensed.exit_code == 0);
  std::istringstream out(sensed.out);
  int k = 0;
  while (std::getline(out, line)) {
    const json j = json::parse(line);
    CHECK(j.at("t") == steps[static_cast<std::size_t>(k)].at("t"));
    CHECK(j.at("detections") == steps[static_cast<std::size_t>(k)].at("detections"));
    ++k;
  }
  CHECK(k == 12);
  // Bad input is named with its line and field.
  const auto bad = test::write_scratch("sense-bad.jsonl", "{\"t\": 0, \"agent\": {\"x\": 1, \"y\": 1}}\n{\"t\": 0, \"agent\": {\"x\": 1, \"y\": 1}}\n");
  const auto refused = test::run_command("(" + bin + " sense --scenario base --seed 5 < " + bad.string() + ")");
  CHECK(refused.exit_code == 2);
  CHECK(refused.err.find("stdin:2: /t 0 must be after the last (0)") != std::string::npos);
}
