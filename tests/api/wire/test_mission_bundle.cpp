// Mission bundles: a bundle written with BundleWriter from hand-made rows reads back field for
// field, and broken bundles are refused with the pointer to what is wrong.
#include <catch2/catch.hpp>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/wire/base64.h"
#include "api/wire/mission_bundle.h"
#include "api/wire/mission_json.h"

using nlohmann::json;
using namespace unisat;
using namespace unisat::api;

namespace {

/// The stored definition of the built-in "base" scenario with seed 3.
json definition() {
  auto r = mission_request_from_json({{"scenario", "base"}, {"seed", 3}});
  REQUIRE(std::holds_alternative<MissionRequest>(r));
  return mission_request_to_json(std::get<MissionRequest>(r));
}

BundleMission mission_row() {
  BundleMission m;
  m.name = "Base Config, \"quoted\"";
  m.state = "finished";
  m.source = "simulated";
  m.planner = "unisat";
  m.scenario = "base";
  m.error = "";
  m.seed = 3;
  m.speed = 2.5;
  m.created_ms = 1700000000123;
  m.updated_ms = 1700000004567;
  return m;
}

json moments(const std::string& label, const char* kind, double r, double x, double y) {
  return {{"label", label},
          {"kind", kind},
          {"r", r},
          {"mean", {x, y}},
          {"cov", {{25.0, 1.5}, {1.5, 36.0}}}};
}

/// A tick message of the stream's shape (api/wire/tick_json.h).
json tick_message(int t, bool with_ospa2) {
  json j{{"type", "tick"},
         {"t", t},
         {"agent", {{"x", 600.0 + 10 * t}, {"y", 600.25}}},
         {"action", t % 12},
         {"action_name", "east"},
         {"replanned", t == 0},
         {"plan", nullptr},
         {"detections", json::array({{612.5, 598.0}})},
         {"estimates", json::array({moments("c0:1", "smc", 0.8, 610.0, 601.0)})},
         {"lmb", json::array({moments("c0:1", "smc", 0.8, 610.0, 601.0),
                              moments("c0:2", "smc", 0.3, 300.0, 900.0),
                              moments("b1:0", "gm", 0.05, 612.5, 598.0)})},
         {"cardinality", {0.2, 0.5, 0.3}},
         {"entropy", 2.75 - 0.125 * t},
         {"hypotheses", 7},
         {"truth", json::array({{{"id", 0}, {"x", 611.0}, {"y", 600.0}}})}};
  if (with_ospa2) j["ospa2"] = 12.5 + t;
  return j;
}

/// A plan in force (api/wire/tick_json.h) whose one candidate flies `path`.
json plan(const json& path) {
  return {{"planned_at", 0},
          {"from", {600.0, 600.25}},
          {"best", 0},
          {"action_name", "stay"},
          {"waypoints", json::array({{600.0, 600.25}})},
          {"candidates",
           json::array(
               {{{"action", 0}, {"action_name", "stay"}, {"value", nullptr}, {"path", path}}})}};
}

/// A cloud of `count` points as the database stores it (db/cloud_blob.h): a 20-byte box, then
/// 6 bytes a point. Its bytes are opaque to the bundle: every byte value occurs.
std::string stored(int count, int salt) {
  std::string b(20 + 6 * static_cast<std::size_t>(count), '\0');
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<char>((i * 37 + static_cast<std::size_t>(salt)) & 0xff);
  return b;
}

/// A version-3 bundle as a version-2 one: no "clouds", every tick's clouds as float32 triples
/// (zeros here; version 2 had every cloud on every tick, which the bundle does not check).
void as_version_2(json& j) {
  j["version"] = 2;
  for (auto& t : j["ticks"]) {
    t.erase("clouds");
    for (auto& p : t["particles"]) p["data"] = base64_encode(std::string(12 * p["count"].get<std::size_t>(), '\0'));
  }
}

std::vector<BundleScan> scan_rows() {
  std::vector<BundleScan> out;
  for (int t = 0; t < 3; ++t) {
    Scan s;
    s.t = t;
    s.agent_m = Vec2(600.0 + 10 * t, 600.25);
    if (t != 1) s.detections_m.push_back(Vec2(612.5, 598.0));
    out.push_back(BundleScan{t, scan_to_json(s).dump()});
  }
  return out;
}

std::vector<BundleTick> tick_rows() {
  std::vector<BundleTick> out;
  for (int t = 0; t < 3; ++t) {
    BundleTick bt;
    bt.t = t;
    bt.at_ms = 1700000001000 + 100 * t;
    bt.agent_x = 600.0 + 10 * t;
    bt.agent_y = 600.25;
    bt.action = t % 12;
    bt.entropy = 2.75 - 0.125 * t;
    if (t != 1) bt.ospa2 = 12.5 + t;
    bt.estimates = 1;
    bt.json = tick_message(t, t != 1).dump();
    // Stored with tick 0, and c0:2 again with tick 2 (it moved); one blob of an odd length in
    // base64 terms.
    if (t == 0) bt.particles.push_back(BundleParticles{"c0:1", 2, stored(2, 1)});
    if (t != 1) bt.particles.push_back(BundleParticles{"c0:2", 1, stored(1, t)});
    bt.clouds = {"c0:1", "c0:2"};
    if (t == 2) {
      bt.particles.push_back(BundleParticles{"b1:0", 0, stored(0, 9)});
      bt.clouds.push_back("b1:0");
    }
    out.push_back(std::move(bt));
  }
  return out;
}

std::vector<BundleEvent> event_rows() {
  return {
      BundleEvent{-1, 1700000000500, "state", json{{"type", "state"}, {"state", "running"}}.dump()},
      BundleEvent{2, 1700000001300, "state",
                  json{{"type", "state"}, {"state", "finished"}, {"t", 2}}.dump()}};
}

std::string write_bundle() {
  BundleWriter w(mission_row(), definition().dump());
  for (const auto& s : scan_rows()) w.add_scan(s);
  for (const auto& t : tick_rows()) w.add_tick(t);
  for (const auto& e : event_rows()) w.add_event(e);
  return std::move(w).finish();
}

MissionBundle ok(const json& j) {
  auto r = parse_bundle(j);
  if (auto* e = std::get_if<ParamError>(&r)) FAIL(e->field << ": " << e->reason);
  return std::get<MissionBundle>(std::move(r));
}

ParamError error_of(const json& j) {
  auto r = parse_bundle(j);
  if (!std::holds_alternative<ParamError>(r)) FAIL("the bundle was accepted");
  return std::get<ParamError>(r);
}

}  // namespace

TEST_CASE("a version-1 bundle's unisat is the paper's planner, unisat-paper", "[mission_bundle]") {
  // Version 1 bundles come from before "unisat" named the goal-directed planner.
  json j = json::parse(write_bundle());
  as_version_2(j);
  j["version"] = 1;
  const MissionBundle b = ok(j);
  CHECK(b.float_clouds);
  CHECK(b.mission.planner == "unisat-paper");
  CHECK(b.request.planner == "unisat-paper");
  CHECK(json::parse(b.definition_json).at("planner") == "unisat-paper");
  // A version-2 bundle's unisat is unisat.
  j["version"] = 2;
  CHECK(ok(j).request.planner == "unisat");
  // Other planners are what they were.
  j["version"] = 1;
  j["mission"]["planner"] = j["definition"]["planner"] = "multiobjective";
  CHECK(ok(j).request.planner == "multiobjective");
}

TEST_CASE("a written bundle reads back field for field", "[mission_bundle]") {
  const std::string text = write_bundle();
  const json j = json::parse(text);  // valid JSON
  CHECK(j["format"] == kBundleFormat);
  CHECK(j["version"] == kBundleVersion);
  CHECK(j["definition"] == definition());
  CHECK(j["ticks"][1]["tick"] == tick_message(1, false));  // embedded as it is
  CHECK(j["mission"]["scenario"] == "base");

  const MissionBundle b = ok(j);
  const BundleMission m = mission_row();
  CHECK(b.mission.name == m.name);
  CHECK(b.mission.state == m.state);
  CHECK(b.mission.source == m.source);
  CHECK(b.mission.planner == m.planner);
  CHECK(b.mission.scenario == m.scenario);
  CHECK(b.mission.error == m.error);
  CHECK(b.mission.seed == m.seed);
  CHECK(b.mission.speed == m.speed);
  CHECK(b.mission.created_ms == m.created_ms);
  CHECK(b.mission.updated_ms == m.updated_ms);
  CHECK(b.definition_json == definition().dump());
  CHECK(b.request.scenario_name == "base");
  CHECK(b.request.seed == 3);
  CHECK(b.request.planner == "unisat");
  CHECK(b.request.scenario.mission.duration_steps == 500);

  const auto scans = scan_rows();
  REQUIRE(b.scans.size() == scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    CHECK(b.scans[i].t == scans[i].t);
    CHECK(b.scans[i].json == scans[i].json);
  }
  const auto ticks = tick_rows();
  REQUIRE(b.ticks.size() == ticks.size());
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const BundleTick& got = b.ticks[i];
    const BundleTick& want = ticks[i];
    INFO("tick " << i);
    CHECK(got.t == want.t);
    CHECK(got.at_ms == want.at_ms);
    CHECK(got.agent_x == want.agent_x);
    CHECK(got.agent_y == want.agent_y);
    CHECK(got.action == want.action);
    CHECK(got.entropy == want.entropy);
    CHECK(got.ospa2 == want.ospa2);
    CHECK(got.estimates == want.estimates);
    CHECK(got.json == want.json);
    CHECK(got.clouds == want.clouds);
    REQUIRE(got.particles.size() == want.particles.size());
    for (std::size_t k = 0; k < want.particles.size(); ++k) {
      CHECK(got.particles[k].label == want.particles[k].label);
      CHECK(got.particles[k].count == want.particles[k].count);
      CHECK(got.particles[k].blob == want.particles[k].blob);
    }
  }
  const auto events = event_rows();
  REQUIRE(b.events.size() == events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    CHECK(b.events[i].t == events[i].t);
    CHECK(b.events[i].at_ms == events[i].at_ms);
    CHECK(b.events[i].kind == events[i].kind);
    CHECK(b.events[i].json == events[i].json);
  }
}

TEST_CASE("an empty mission, null scenario and the writer's order", "[mission_bundle]") {
  auto r = mission_request_from_json([] {
    json d = definition();
    d.erase("scenario_name");
    return d;
  }());
  REQUIRE(std::holds_alternative<MissionRequest>(r));
  BundleMission m = mission_row();
  m.scenario = "";
  m.state = "draft";
  m.error = "line one\nline \"two\" \xc3\xa9";
  const std::string text =
      BundleWriter(m, mission_request_to_json(std::get<MissionRequest>(r)).dump()).finish();
  const json j = json::parse(text);
  CHECK(j["mission"]["scenario"].is_null());
  CHECK(j["scans"] == json::array());
  CHECK(j["ticks"] == json::array());
  CHECK(j["events"] == json::array());
  const MissionBundle b = ok(j);
  CHECK(b.mission.scenario.empty());
  CHECK(b.mission.error == m.error);
  CHECK(b.ticks.empty());

  // Only events: the sections before them are closed empty.
  BundleWriter w(m, mission_request_to_json(std::get<MissionRequest>(r)).dump());
  w.add_event(BundleEvent{-1, 5, "created", "{}"});
  const MissionBundle e = ok(json::parse(std::move(w).finish()));
  REQUIRE(e.events.size() == 1);
  CHECK(e.events[0].kind == "created");

  BundleWriter bad(mission_row(), definition().dump());
  bad.add_tick(tick_rows()[0]);
  CHECK_THROWS_AS(bad.add_scan(scan_rows()[0]), std::logic_error);
  bad.add_event(event_rows()[0]);
  CHECK_THROWS_AS(bad.add_tick(tick_rows()[1]), std::logic_error);
}

TEST_CASE("broken bundles are refused at the broken field", "[mission_bundle]") {
  const json good = json::parse(write_bundle());
  struct Case {
    const char* what;
    std::function<void(json&)> breaks;
    const char* field;
    const char* reason;  // exact, or nullptr
  };
  const Case cases[] = {
      {"not an object", [](json& j) { j = json::array(); }, "", nullptr},
      {"wrong format", [](json& j) { j["format"] = "unisat-mission"; }, "/format", nullptr},
      {"no format", [](json& j) { j.erase("format"); }, "/format", nullptr},
      {"version 4", [](json& j) { j["version"] = 4; }, "/version",
       "version 4 is not supported: this server reads versions 1 to 3"},
      {"version 0", [](json& j) { j["version"] = 0; }, "/version",
       "version 0 is not supported: this server reads versions 1 to 3"},
      {"version as text", [](json& j) { j["version"] = "1"; }, "/version", nullptr},
      {"version 1.5", [](json& j) { j["version"] = 1.5; }, "/version", nullptr},
      {"an unknown top-level field", [](json& j) { j["comment"] = "hi"; }, "/comment", nullptr},
      {"missing definition", [](json& j) { j.erase("definition"); }, "/definition", "is required"},
      {"bad definition field", [](json& j) { j["definition"]["sensor"]["p_d"] = 2.0; },
       "/definition/sensor/p_d", nullptr},
      {"definition not an object", [](json& j) { j["definition"] = 5; }, "/definition", nullptr},
      {"bad state", [](json& j) { j["mission"]["state"] = "sleeping"; }, "/mission/state", nullptr},
      {"missing mission field", [](json& j) { j["mission"].erase("error"); }, "/mission/error",
       "is required"},
      {"unknown mission field", [](json& j) { j["mission"]["owner"] = "me"; }, "/mission/owner",
       nullptr},
      {"seed out of range", [](json& j) { j["mission"]["seed"] = -3; }, "/mission/seed", nullptr},
      {"created_ms not an integer", [](json& j) { j["mission"]["created_ms"] = 1.5; },
       "/mission/created_ms", nullptr},
      {"scenario a number", [](json& j) { j["mission"]["scenario"] = 1; }, "/mission/scenario",
       nullptr},
      {"planner mismatch", [](json& j) { j["mission"]["planner"] = "random"; }, "/mission/planner",
       "'random' does not match the definition's planner 'unisat'"},
      {"source mismatch", [](json& j) { j["mission"]["source"] = "live"; }, "/mission/source",
       nullptr},
      {"seed mismatch", [](json& j) { j["mission"]["seed"] = 4; }, "/mission/seed",
       "4 does not match the definition's seed 3"},
      {"scenario mismatch", [](json& j) { j["mission"]["scenario"] = "bimodal"; },
       "/mission/scenario", nullptr},
      {"bad scan", [](json& j) { j["scans"][1]["agent"]["x"] = "east"; }, "/scans/1/agent/x",
       nullptr},
      {"scans out of order", [](json& j) { std::swap(j["scans"][0], j["scans"][1]); }, "/scans/1/t",
       nullptr},
      {"scan beyond the duration", [](json& j) { j["scans"][2]["t"] = 500; }, "/scans/2/t",
       nullptr},
      {"ticks out of order", [](json& j) { std::swap(j["ticks"][1], j["ticks"][2]); }, "/ticks/2/t",
       "1 is not after the previous tick's 2: ticks are out of order"},
      {"tick t negative", [](json& j) { j["ticks"][0]["t"] = -1; }, "/ticks/0/t", nullptr},
      {"tick beyond the duration",
       [](json& j) {
         j["ticks"][2]["t"] = 500;
         j["ticks"][2]["tick"]["t"] = 500;
       },
       "/ticks/2/t", nullptr},
      {"tick t mismatch", [](json& j) { j["ticks"][1]["tick"]["t"] = 2; }, "/ticks/1/tick/t",
       "2 does not match the entry's t 1"},
      {"at_ms missing", [](json& j) { j["ticks"][1].erase("at_ms"); }, "/ticks/1/at_ms",
       "is required"},
      {"tick not a tick", [](json& j) { j["ticks"][0]["tick"]["type"] = "particles"; },
       "/ticks/0/tick/type", nullptr},
      {"tick message not an object", [](json& j) { j["ticks"][0]["tick"] = "{}"; }, "/ticks/0/tick",
       nullptr},
      {"agent without y", [](json& j) { j["ticks"][0]["tick"]["agent"].erase("y"); },
       "/ticks/0/tick/agent/y", nullptr},
      {"action not an integer", [](json& j) { j["ticks"][0]["tick"]["action"] = 0.5; },
       "/ticks/0/tick/action", nullptr},
      {"entropy missing", [](json& j) { j["ticks"][0]["tick"].erase("entropy"); },
       "/ticks/0/tick/entropy", nullptr},
      {"ospa2 not a number", [](json& j) { j["ticks"][0]["tick"]["ospa2"] = "12"; },
       "/ticks/0/tick/ospa2", nullptr},
      // The server reads these back from a stored tick (the views of a loaded mission, the
      // particle frames, tracks.csv, GeoJSON, CoT): an import without them was a 500 on every
      // later read of the mission (found by tests/fuzz/fuzz_http_path).
      {"action_name missing", [](json& j) { j["ticks"][2]["tick"].erase("action_name"); },
       "/ticks/2/tick/action_name", "is required"},
      {"plan missing", [](json& j) { j["ticks"][2]["tick"].erase("plan"); }, "/ticks/2/tick/plan",
       "is required"},
      {"plan with a bad path",
       [](json& j) {
         j["ticks"][0]["tick"]["plan"] = plan(json::array({json::array({1, "x"})}));
       },
       "/ticks/0/tick/plan/candidates/0/path/0/1", nullptr},
      {"plan without candidates",
       [](json& j) {
         j["ticks"][0]["tick"]["plan"] = plan(json::array());
         j["ticks"][0]["tick"]["plan"].erase("candidates");
       },
       "/ticks/0/tick/plan/candidates", "is required"},
      {"cardinality not an array", [](json& j) { j["ticks"][0]["tick"]["cardinality"] = 0.5; },
       "/ticks/0/tick/cardinality", nullptr},
      {"hypotheses missing", [](json& j) { j["ticks"][1]["tick"].erase("hypotheses"); },
       "/ticks/1/tick/hypotheses", "is required"},
      {"estimate without mean",
       [](json& j) { j["ticks"][1]["tick"]["estimates"][0].erase("mean"); },
       "/ticks/1/tick/estimates/0/mean", "is required"},
      {"estimate kind a number", [](json& j) { j["ticks"][1]["tick"]["estimates"][0]["kind"] = 1; },
       "/ticks/1/tick/estimates/0/kind", nullptr},
      {"estimate cov not 2x2",
       [](json& j) {
         j["ticks"][0]["tick"]["estimates"][0]["cov"] = json::array({{1.0, 0.0}});
       },
       "/ticks/0/tick/estimates/0/cov", nullptr},
      {"lmb r null", [](json& j) { j["ticks"][2]["tick"]["lmb"][0]["r"] = nullptr; },
       "/ticks/2/tick/lmb/0/r", nullptr},
      {"lmb component without label",
       [](json& j) { j["ticks"][2]["tick"]["lmb"][1].erase("label"); }, "/ticks/2/tick/lmb/1/label",
       nullptr},
      {"unknown estimate label",
       [](json& j) { j["ticks"][1]["tick"]["estimates"][0]["label"] = "c0:9"; },
       "/ticks/1/tick/estimates/0/label", "'c0:9' is not a label of this tick's belief"},
      {"unknown particle label", [](json& j) { j["ticks"][0]["particles"][1]["label"] = "c7:1"; },
       "/ticks/0/particles/1/label", "'c7:1' is not a label of this tick's belief"},
      {"particle label twice",
       [](json& j) { j["ticks"][0]["particles"][1] = j["ticks"][0]["particles"][0]; },
       "/ticks/0/particles/1/label", nullptr},
      {"particles with an unknown field", [](json& j) { j["ticks"][0]["particles"][0]["r"] = 0.5; },
       "/ticks/0/particles/0/r", nullptr},
      {"too many particles", [](json& j) { j["ticks"][0]["particles"][0]["count"] = 1000001; },
       "/ticks/0/particles/0/count", nullptr},
      {"bad base64", [](json& j) { j["ticks"][0]["particles"][0]["data"] = "AAAA AAA"; },
       "/ticks/0/particles/0/data", nullptr},
      {"wrong data length", [](json& j) { j["ticks"][0]["particles"][0]["count"] = 3; },
       "/ticks/0/particles/0/data",
       "decodes to 32 bytes, not the 38 of 3 particles (a 20-byte box, then 6 bytes each: uint16 x, y, w)"},
      {"wrong data length, version 2", [](json& j) { as_version_2(j); j["ticks"][0]["particles"][0]["count"] = 3; },
       "/ticks/0/particles/0/data",
       "decodes to 24 bytes, not the 36 of 3 particles (12 bytes each: float32 x, y, w)"},
      {"clouds in a version-2 bundle", [](json& j) { as_version_2(j); j["ticks"][1]["clouds"] = json::array(); },
       "/ticks/1/clouds", nullptr},
      {"a cloud never stored", [](json& j) { j["ticks"][0]["particles"].erase(0); },
       "/ticks/0/clouds/0", "'c0:1' has no cloud in this tick's particles or an earlier tick's"},
      {"a cloud of no label", [](json& j) { j["ticks"][1]["clouds"].push_back("c8:8"); },
       "/ticks/1/clouds/2", "'c8:8' is not a label of this tick's belief"},
      {"a cloud twice", [](json& j) { j["ticks"][1]["clouds"].push_back("c0:1"); },
       "/ticks/1/clouds/2", "'c0:1' is listed twice"},
      {"scan without tick",
       [](json& j) {
         j["ticks"].erase(2);
         j["events"].erase(1);
       },
       "/scans/2", "no tick with t=2"},
      {"scan without tick, in the middle", [](json& j) { j["ticks"].erase(1); }, "/scans/1",
       "no tick with t=1"},
      {"tick without scan", [](json& j) { j["scans"].erase(1); }, "/ticks/1", "no scan with t=1"},
      {"event beyond last tick", [](json& j) { j["events"][1]["t"] = 3; }, "/events/1/t",
       "3 is beyond the last tick's t 2"},
      {"event t below -1", [](json& j) { j["events"][0]["t"] = -2; }, "/events/0/t", nullptr},
      {"event without kind", [](json& j) { j["events"][0]["kind"] = ""; }, "/events/0/kind",
       nullptr},
      {"event not an object", [](json& j) { j["events"][0]["event"] = json::array(); },
       "/events/0/event", nullptr},
      {"event at_ms text", [](json& j) { j["events"][0]["at_ms"] = "now"; }, "/events/0/at_ms",
       nullptr},
      {"ticks not an array", [](json& j) { j["ticks"] = json::object(); }, "/ticks", nullptr},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    json j = good;
    c.breaks(j);
    const ParamError e = error_of(j);
    CHECK(e.field == c.field);
    if (c.reason) CHECK(e.reason == c.reason);
    CHECK_FALSE(e.reason.empty());
  }
  ok(good);  // the cases broke copies

  // What the engine may write is accepted: a NaN (null) where a reader takes null, and a plan.
  json nan = good;
  nan["ticks"][0]["tick"]["plan"] = plan(json::array({{610.0, 600.25}, {620.0, 600.25}}));
  nan["ticks"][0]["tick"]["estimates"][0]["r"] = nullptr;
  nan["ticks"][0]["tick"]["estimates"][0]["cov"][0][1] = nullptr;
  nan["ticks"][0]["tick"]["cardinality"][1] = nullptr;
  ok(nan);
}
