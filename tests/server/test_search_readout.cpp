// The search readout end to end, on a real `unisat serve` with a real SQLite file: every
// tick's areas and mission summary, the same in the stream, the stored ticks, /belief, the
// replay and areas.csv; the stop rule ending a live mission; bad stop rules refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using namespace unisat::test;

namespace {

const std::string kApi = "/api/v1/missions/";

/// One small cluster under a live agent that never moves: empty scans rule its objects out.
json ruled_out_live(const json& stop) {
  return {{"source", "live"},
          {"seed", 2},
          {"workspace", {{"width", 1200}, {"height", 1200}}},
          {"clusters",
           json::array({{{"name", "meadow"},
                         {"spatial", {{"type", "gaussian"}, {"mean", {600, 600}}, {"cov", {{144, 0}, {0, 144}}}}},
                         {"cardinality", {0.5, 0.5}}}})},
          {"agent", {{"start", {600, 600}}}},
          {"filter", {{"particles", 200}}},
          {"duration", 50},
          {"stop", stop}};
}

std::string empty_scan(int t) { return json{{"t", t}, {"agent", {{"x", 600}, {"y", 600}}}}.dump(); }

}  // namespace

TEST_CASE("every tick carries the readout, the same in the stream, the store, /belief and areas.csv",
          "[search_readout]") {
  ServerProcess server(fresh_db("readout.db"));
  HttpClient c(server.port());
  const json def = short_mission(25, 0, 4);
  const std::size_t clusters = def.at("clusters").size();
  const std::string id = create(c, def);
  WsClient ws(server.port(), kApi + id + "/stream?particles=0");
  REQUIRE(c.post(kApi + id + "/start", R"({"speed": 0})").status == 200);
  std::map<int, json> streamed;
  while (auto msg = ws.read(60s)) {
    const json j = json::parse(*msg);
    if (j.at("type") == "tick") streamed[j.at("t").get<int>()] = j;
    if (j.at("type") == "state" && j.at("state") == "finished") break;
  }
  const std::vector<std::string> stored = stored_ticks(c, id);
  REQUIRE(stored.size() == 25);
  json last;
  for (const auto& text : stored) {
    const json t = json::parse(text);
    INFO("tick " << t.at("t"));
    REQUIRE(t.at("areas").size() == clusters);
    const json& m = t.at("mission");
    double sum = 0.0;
    for (const auto& a : t.at("areas")) {
      sum += a.at("expected").get<double>();
      CHECK(a.at("poa").get<double>() >= 0.0);
      CHECK(a.at("poa").get<double>() <= 1.0 + 1e-12);
      CHECK(a.at("pod").get<double>() >= -1e-9);
    }
    CHECK(std::abs(sum - m.at("expected_remaining").get<double>()) < 1e-9);
    CHECK(m.at("p_all_found").get<double>() <= 1.0 + 1e-12);
    // What the stream sent is what is stored.
    if (streamed.count(t.at("t").get<int>())) {
      CHECK(streamed.at(t.at("t").get<int>()).at("areas") == t.at("areas"));
      CHECK(streamed.at(t.at("t").get<int>()).at("mission") == t.at("mission"));
    }
    last = t;
  }
  CHECK(streamed.size() > 0);
  // The plan's outlook: a horizon and both ends.
  REQUIRE(last.at("plan").contains("outlook"));
  CHECK(last.at("plan").at("outlook").at("predicted").at("areas").size() == clusters);
  const json belief = c.get(kApi + id + "/belief").json();
  CHECK(belief.at("areas") == last.at("areas"));
  CHECK(belief.at("mission") == last.at("mission"));

  const auto r = c.get(kApi + id + "/areas.csv");
  REQUIRE(r.status == 200);
  CHECK(r.headers.at("content-type").rfind("text/csv", 0) == 0);
  std::istringstream in(r.body);
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line.rfind("t,time_s,area,cluster,expected_start,expected,poa_start,poa,pod,", 0) == 0);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> col;
    std::istringstream cells(line.substr(0, line.size() - 1));  // the CR
    for (std::string cell; std::getline(cells, cell, ',');) col.push_back(cell);
    rows.push_back(col);
  }
  REQUIRE(rows.size() == 25 * (clusters + 1));
  // The last tick's rows read back its numbers exactly.
  const std::size_t at = 24 * (clusters + 1);
  for (std::size_t k = 0; k < clusters; ++k) {
    const json& a = last.at("areas")[k];
    CHECK(std::stoi(rows[at + k][0]) == 24);
    CHECK(rows[at + k][2] == a.at("name"));
    CHECK(std::stod(rows[at + k][7]) == a.at("poa").get<double>());
    CHECK(std::stod(rows[at + k][8]) == a.at("pod").get<double>());
  }
  CHECK(rows[at + clusters][2] == "mission");
  CHECK(std::stod(rows[at + clusters][13]) == last.at("mission").at("p_all_found").get<double>());
  CHECK(c.get(kApi + "m-0000000000000000/areas.csv").status == 404);
  CHECK(server.stop() == 0);
}

TEST_CASE("a stop rule ends a live mission at the tick it fires, and no scan is taken after", "[search_readout]") {
  ServerProcess server(fresh_db("readout-stop.db"));
  HttpClient c(server.port());
  const std::string id = create(c, ruled_out_live({{"p_all_found", 0.95}}));
  REQUIRE(c.post(kApi + id + "/start", "").status == 200);
  // P(N = 0) after k empty scans: 0.5 / (0.5 + 0.5 (1 - P_D)^k) = 0.895, 0.986: fires at t = 1.
  const auto r0 = c.post(kApi + id + "/scans", empty_scan(0));
  REQUIRE(r0.status == 200);
  CHECK_FALSE(r0.json().at("tick").contains("stop"));
  CHECK(mission(c, id).at("state") == "running");
  const auto r1 = c.post(kApi + id + "/scans", empty_scan(1));
  REQUIRE(r1.status == 200);
  const json tick = r1.json().at("tick");
  CHECK(tick.at("mission").at("p_all_found").get<double>() >= 0.95);
  REQUIRE(tick.contains("stop"));
  const std::string why = tick.at("stop");
  CHECK(why.find("p_all_found") != std::string::npos);
  CHECK(why.find("at tick 1") != std::string::npos);
  const json m = mission(c, id);
  CHECK(m.at("state") == "finished");
  const auto after = c.post(kApi + id + "/scans", empty_scan(2));
  CHECK(after.status == 409);
  // The state event names the rule.
  const json bundle = c.get(kApi + id + "/export").json();
  bool named = false;
  for (const auto& e : bundle.at("events"))
    if (e.dump().find("stop rule p_all_found") != std::string::npos) named = true;
  CHECK(named);
  CHECK(server.stop() == 0);
}

TEST_CASE("a bad stop rule is refused with the field it names, and nothing is stored", "[search_readout]") {
  ServerProcess server(fresh_db("readout-bad.db"));
  HttpClient c(server.port());
  struct Case {
    json stop;
    const char* pointer;
  };
  for (const Case& k : {Case{{{"p_all_found", 1.5}}, "/stop/p_all_found"},
                        Case{{{"expected_remaining", -0.1}}, "/stop/expected_remaining"},
                        Case{{{"p_all_found", 0.9}, {"when", 3}}, "/stop/when"},
                        Case{json::object(), "/stop"},
                        Case{json("soon"), "/stop"}}) {
    const auto r = c.post("/api/v1/missions", ruled_out_live(k.stop).dump());
    INFO(k.stop.dump() << ": " << r.body);
    CHECK(r.status == 422);
    CHECK(r.headers.at("content-type") == "application/problem+json");
    CHECK(r.json().value("pointer", "") == k.pointer);
  }
  CHECK(c.get("/api/v1/missions").json().at("missions").empty());
  CHECK(server.stop() == 0);
}
