// Hostile requests against a real `unisat serve`, one table: each row is sent on its own
// connection and must get its 4xx (a problem naming the field where there is one) or a closed
// connection; after every row the server still answers, and nothing a refused request carried
// was stored. Raw rows go through a plain socket so that malformed HTTP reaches the server as
// written.
#include <catch2/catch.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/http_client.h"
#include "tests/support/mission_helpers.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace std::chrono_literals;

namespace {

/// A JSON request: its body and the answer it must get.
struct JsonRow {
  std::string name;
  std::string method;
  std::string target;  ///< {id} is replaced by a mission's id
  std::string body;
  std::set<int> status;
  std::string pointer;  ///< the problem's "pointer" must start with this ("" = not checked)
};

/// A raw request: bytes written as they are; `status` 0 means the connection must be closed
/// without an answer (or with any 4xx, when `or_4xx`).
struct RawRow {
  std::string name;
  std::string bytes;
  std::set<int> status;
};

std::string mission_with(const std::function<void(json&)>& edit) {
  json m = short_mission(5, 0);
  edit(m);
  return m.dump();
}

/// A simple polygon of 9993 vertices built so that each edge overlaps about a thousand others
/// in x and in y: a zig-zag of 9990 teeth across 1000 m, closed down its west side, mapped by
/// (x + y, y - x) (exact on integers). The simplicity check gives up on it instead of testing
/// ten million pairs.
json intricate_polygon() {
  json v = json::array();
  auto add = [&](double x, double y) { v.push_back({x + y + 20, y - x + 2000}); };
  for (int k = 0; k <= 9990; ++k) add(k % 2 ? 1000.0 : 0.0, k);
  add(-10, 9990);
  add(-10, 0);
  return v;
}

/// Writes `bytes`, half-closes, and reads until the server closes (at most 5 s). Returns the
/// answer's status, 0 when the connection closed without one.
int raw_status(std::uint16_t port, const std::string& bytes, std::string* reply = nullptr) {
  RawConnection c(port);
  c.send(bytes);
  c.shutdown_write();
  c.wait_closed(5s);
  if (reply) *reply = c.received();
  if (c.received().rfind("HTTP/1.1 ", 0) != 0) return 0;
  return std::stoi(c.received().substr(9, 3));
}

std::string get_request(const std::string& target, const std::string& extra = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "Connection: close\r\n\r\n";
}

}  // namespace

TEST_CASE("hostile requests each get their 4xx naming the field, and the server keeps serving and storing nothing of them",
          "[hostile]") {
  const auto db = fresh_db("hostile.db");
  ServerProcess server(db);
  HttpClient c(server.port());
  const std::string id = create(c, short_mission(5, 0));
  const std::string deep(200000, '[');
  std::string million = "[1";
  for (int i = 1; i < 1000000; ++i) million += ",0";
  million += "]";

  const std::vector<JsonRow> rows = {
      {"a number beyond double", "POST", "/api/v1/missions", R"({"scenario": "base", "seed": 1e400})", {400, 422}, ""},
      {"a seed beyond 64 bits", "POST", "/api/v1/missions", R"({"scenario": "base", "seed": 18446744073709551616})", {422}, "/seed"},
      {"a negative seed", "POST", "/api/v1/missions", R"({"scenario": "base", "seed": -1})", {422}, "/seed"},
      {"NaN spelled in JSON", "POST", "/api/v1/missions", R"({"scenario": "base", "seed": NaN})", {400}, ""},
      {"Infinity spelled in JSON", "POST", "/api/v1/missions", mission_with([](json& m) { m["duration"] = 1; }).replace(0, 1, R"({"speed": Infinity, )"), {400}, ""},
      {"a huge duration", "POST", "/api/v1/missions", mission_with([](json& m) { m["duration"] = 1e300; }), {422}, "/duration"},
      {"a huge particle count", "POST", "/api/v1/missions", mission_with([](json& m) { m["filter"]["particles"] = 2147483648.0; }), {422}, "/filter/particles"},
      {"a huge workspace", "POST", "/api/v1/missions", mission_with([](json& m) { m["workspace"]["width"] = 1e308; }), {422}, "/workspace/width"},
      {"a grid of 10^10 cells", "POST", "/api/v1/missions", mission_with([](json& m) { m["workspace"] = {{"width", 1e5}, {"height", 1e5}}; m["agent"]["start"] = {10, 10}; m["planner"] = "multiobjective"; m["planner_params"] = {{"grid_cell", 1}}; }), {422}, "/planner_params/grid_cell"},
      {"a lawnmower with no lane spacing", "POST", "/api/v1/missions", mission_with([](json& m) { m["sensor"]["r_in"] = 0; m["planner"] = "lawnmower"; }), {422}, "/planner_params/lane_spacing"},
      {"a 201-byte name", "POST", "/api/v1/missions", mission_with([](json& m) { m["name"] = std::string(201, 'n'); }), {422}, "/name"},
      {"deep nesting", "POST", "/api/v1/missions", deep, {400}, ""},
      {"deep nesting inside a field", "POST", "/api/v1/missions", mission_with([](json& m) { m["name"] = json::array(); }).replace(1, 0, "\"x\": " + std::string(5000, '[') + std::string(5000, ']') + ", "), {400}, ""},
      {"a 10^6-element cardinality", "POST", "/api/v1/missions", mission_with([&](json& m) { m["clusters"][0]["cardinality"] = json::parse(million); }), {422}, "/clusters/0/cardinality"},
      {"a negative covariance", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][0]["spatial"]["cov"] = {{-3600, 0}, {0, 3600}}; }), {422}, "/clusters/0/spatial/cov"},
      {"a covariance that is not positive definite", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][1]["spatial"]["cov"] = {{100, 200}, {200, 100}}; }), {422}, "/clusters/1/spatial/cov"},
      {"an asymmetric covariance", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][1]["spatial"]["cov"] = {{100, 1}, {0, 100}}; }), {422}, "/clusters/1/spatial/cov"},
      {"a polygon too intricate to check", "POST", "/api/v1/missions", mission_with([](json& m) { m["workspace"] = {{"width", 30000}, {"height", 30000}}; m["clusters"][0]["spatial"] = {{"type", "uniform_polygon"}, {"vertices", intricate_polygon()}}; }), {422}, "/clusters/0/spatial/vertices"},
      {"a self-intersecting polygon", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][0]["spatial"] = {{"type", "uniform_polygon"}, {"vertices", {{100, 100}, {300, 300}, {300, 100}, {100, 300}}}}; }), {422}, "/clusters/0/spatial/vertices"},
      {"a polygon of two vertices", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][0]["spatial"] = {{"type", "uniform_polygon"}, {"vertices", {{100, 100}, {300, 300}}}}; }), {422}, "/clusters/0/spatial/vertices"},
      {"a zero-area workspace", "POST", "/api/v1/missions", mission_with([](json& m) { m["workspace"]["height"] = 0; }), {422}, "/workspace/height"},
      {"a negative workspace", "POST", "/api/v1/missions", mission_with([](json& m) { m["workspace"]["width"] = -5; }), {422}, "/workspace/width"},
      {"an agent outside the workspace", "POST", "/api/v1/missions", mission_with([](json& m) { m["agent"]["start"] = {-1e9, 5}; }), {422}, "/agent/start"},
      {"cardinality of negative mass", "POST", "/api/v1/missions", mission_with([](json& m) { m["clusters"][0]["cardinality"] = {1.5, -0.5}; }), {422}, "/clusters/0/cardinality"},
      {"P_D above one", "POST", "/api/v1/missions", mission_with([](json& m) { m["sensor"]["p_d"] = 1.0000001; }), {422}, "/sensor/p_d"},
      {"invalid UTF-8 in a name", "POST", "/api/v1/missions", std::string("{\"scenario\": \"base\", \"name\": \"\xff\xfe\"}"), {400}, ""},
      {"a NUL escaped in a name", "POST", "/api/v1/missions", R"({"scenario": "base", "name": "a\u0000b"})", {422}, "/name"},
      {"an unknown field", "POST", "/api/v1/missions", R"({"scenario": "base", "sede": 1})", {422}, "/sede"},
      {"a body that is not JSON", "POST", "/api/v1/missions", "scenario=base", {400}, ""},
      {"a body that is a JSON string", "POST", "/api/v1/missions", R"("base")", {422}, ""},
      {"a scan far outside the workspace", "POST", "/api/v1/missions/{id}/scans", R"({"t": 0, "agent": {"x": 1e308, "y": 1}})", {409, 422}, ""},
      {"a limit out of range", "GET", "/api/v1/missions?limit=1000000000000", "", {422}, ""},
      {"a negative tick range", "GET", "/api/v1/missions/{id}/ticks?from=-5&to=-9", "", {422}, ""},
      {"a garbage cursor", "GET", "/api/v1/missions?cursor=%00%ff%27%20OR%201%3D1", "", {422}, ""},
      {"an unknown query parameter", "GET", "/api/v1/missions?state=running&drop=table", "", {422}, ""},
      {"SQL in an id", "GET", "/api/v1/missions/x'%20OR%20'1'%3D'1", "", {404}, ""},
      {"dot-dot in the API path", "GET", "/api/v1/missions/../../../etc/passwd", "", {404}, ""},
      {"encoded dot-dot", "GET", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "", {400, 404}, ""},
      {"an encoded slash in an id", "POST", "/api/v1/missions/{id}%2Fstart", "{}", {400}, ""},
      {"an encoded NUL in the path", "GET", "/api/v1/missions/%00", "", {400}, ""},
  };

  for (const auto& row : rows) {
    INFO(row.name);
    std::string target = row.target;
    if (const auto at = target.find("{id}"); at != std::string::npos) target.replace(at, 4, id);
    HttpClient fresh(server.port());
    const auto r = fresh.request(row.method, target, row.body,
                                 row.method == "POST" ? std::map<std::string, std::string>{{"Content-Type", "application/json"}}
                                                      : std::map<std::string, std::string>{});
    INFO("answered " << r.status << ": " << r.body.substr(0, 400));
    CHECK(row.status.count(r.status) == 1);
    CHECK(r.header("content-type") == "application/problem+json");
    const json p = json::parse(r.body, nullptr, false);
    REQUIRE_FALSE(p.is_discarded());
    const std::string detail = p.value("detail", "");
    CHECK(!detail.empty());
    CHECK(detail.size() < 2000);  // the input is not echoed back in bulk
    // No SQL, no stack trace, no exception class in an error body.
    for (const char* leak : {"SELECT", "sqlite", "std::", "what()", "terminate", "0x7f"})
      CHECK(r.body.find(leak) == std::string::npos);
    if (!row.pointer.empty()) CHECK(p.value("pointer", "").rfind(row.pointer, 0) == 0);
    CHECK(c.get("/healthz").status == 200);
  }

  // Unicode names are names: stored and given back as sent.
  const std::string name = "Zo\u00eb \U0001F6F0 \u2211 \u0645\u0647\u0645\u0629";
  const auto made = c.post("/api/v1/missions", mission_with([&](json& m) { m["name"] = name; }));
  REQUIRE(made.status == 201);
  CHECK(mission(c, made.json().at("id")).at("name") == name);

  const std::vector<RawRow> raw = {
      {"an oversize header", "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(64 << 10, 'a') + "\r\n\r\n", {431}},
      {"ten thousand headers", [] {
         std::string s = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
         for (int i = 0; i < 10000; ++i) s += "X-" + std::to_string(i) + ": y\r\n";
         return s + "\r\n";
       }(), {431}},
      {"an oversize URL", get_request("/api/v1/missions/" + std::string(100 << 10, 'a')), {431, 414}},
      {"a body larger than declared limits", "POST /api/v1/missions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 99999999999\r\n\r\n{", {413}},
      {"a negative Content-Length", "POST /api/v1/missions HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n", {400}},
      {"two Content-Lengths", "POST /api/v1/missions HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nContent-Length: 3\r\n\r\n{}", {400}},
      {"a bad chunk size", "POST /api/v1/missions HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n", {400}},
      {"not HTTP at all", std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11), {0, 400}},
      {"a bare newline request line", "GET\n\n", {0, 400}},
      {"HTTP/0.9", "GET /healthz\r\n\r\n", {0, 400}},
      {"an unknown method", "BREW /api/v1/missions HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", {400, 405}},
      {"a WebSocket upgrade with a bad key", "GET /api/v1/missions/" + id + "/stream HTTP/1.1\r\nHost: x\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: !\r\n\r\n", {400}},
  };
  for (const auto& row : raw) {
    INFO(row.name);
    std::string reply;
    const int status = raw_status(server.port(), row.bytes, &reply);
    INFO("reply: " << reply.substr(0, 300));
    CHECK(row.status.count(status) == 1);
    CHECK(c.get("/healthz").status == 200);
  }

  // Slowloris: 200 connections each trickling a header never finished; others are served
  // meanwhile (test_http_server checks that such a connection is closed after read_timeout).
  {
    std::vector<std::unique_ptr<RawConnection>> slow;
    for (int i = 0; i < 200; ++i) {
      slow.push_back(std::make_unique<RawConnection>(server.port()));
      slow.back()->send("GET /healthz HTTP/1.1\r\nX-Slow: ");
    }
    for (int round = 0; round < 5; ++round) {
      for (auto& s : slow) s->send("a");
      HttpClient other(server.port());
      CHECK(other.get("/api/v1/missions/" + id).status == 200);
      std::this_thread::sleep_for(100ms);
    }
  }

  // Only the two good missions were stored, and the first is as it was created.
  const auto list = c.get("/api/v1/missions?limit=500").json().at("missions");
  CHECK(list.size() == 2);
  CHECK(mission(c, id).at("state") == "draft");
  CHECK(server.stop() == 0);
}
