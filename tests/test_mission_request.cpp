// POST /missions bodies: the two forms, the server fields, and errors with pointers.
#include <catch2/catch.hpp>

#include <fstream>

#include "api/mission_request.h"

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
