// The OpenAPI document (api/routes/openapi.json, served at /api/v1/openapi.json) against the server:
// its paths and methods are exactly the router's routes, it lints clean with Redocly, and every
// documented route of a real `unisat serve` answers a status the document lists, with a body
// of the documented media type and schema.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "api/routes/basemap_routes.h"
#include "api/routes/mission_routes.h"
#include "api/routes/router.h"
#include "db/store.h"
#include "server/runtime/basemap_set.h"
#include "server/runtime/mission_manager.h"
#include "server/telemetry/metrics.h"
#include "tests/support/cli_runner.h"
#include "tests/support/http_client.h"
#include "tests/support/server_process.h"

using nlohmann::json;
using namespace unisat::test;
using namespace std::chrono_literals;

namespace {

const char* const kMethods[] = {"get", "put", "post", "delete", "patch", "head", "options", "trace"};

/// (METHOD, pattern), the method in upper case.
using Operation = std::pair<std::string, std::string>;

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const json& document() {
  static const json doc = json::parse(unisat::api::openapi_document());
  return doc;
}

std::set<Operation> documented_operations(const json& doc) {
  std::set<Operation> out;
  for (const auto& [path, item] : doc.at("paths").items())
    for (const char* m : kMethods)
      if (item.contains(m)) out.emplace(upper(m), path);
  return out;
}

/// The route table of a real MissionManager on a scratch database.
std::vector<unisat::api::RouteInfo> real_routes() {
  const auto db = scratch_dir() / "openapi_routes.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
  auto opened = unisat::db::Store::open(db.string());
  if (auto* e = std::get_if<std::string>(&opened)) FAIL("cannot open the scratch database: " << *e);
  auto store = std::get<std::unique_ptr<unisat::db::Store>>(std::move(opened));
  unisat::server::Metrics metrics;
  unisat::server::MissionManager manager(*store, metrics, {});
  unisat::api::Router router;
  unisat::api::add_mission_routes(router, manager);
  unisat::api::add_basemap_routes(router, std::make_shared<unisat::server::BasemapSet>());
  return router.routes();
}

/// A route's operation as the document has it: a WebSocket endpoint is a GET.
Operation operation_of(const unisat::api::RouteInfo& r) { return {r.method == "WS" ? "GET" : r.method, r.pattern}; }

const json& resolve(const json& doc, const json& node) {
  const json* n = &node;
  for (int hops = 0; n->is_object() && n->contains("$ref") && hops < 16; ++hops) {
    const std::string ref = n->at("$ref").get<std::string>();
    REQUIRE(ref.rfind("#/", 0) == 0);
    n = &doc.at(json::json_pointer(ref.substr(1)));
  }
  return *n;
}

// ---- a small JSON Schema (2020-12) checker: the keywords the document uses ----

bool is_type(const json& v, const std::string& t) {
  if (t == "null") return v.is_null();
  if (t == "boolean") return v.is_boolean();
  if (t == "string") return v.is_string();
  if (t == "array") return v.is_array();
  if (t == "object") return v.is_object();
  if (t == "number") return v.is_number();
  if (t == "integer")
    return v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  return false;
}

/// "" when `v` is valid against `schema`, else why not (at JSON pointer `at`).
std::string check(const json& doc, const json& schema_in, const json& v, const std::string& at, int depth = 0) {
  if (depth > 64) return at + ": schema nests too deep";
  if (schema_in.is_boolean()) return schema_in.get<bool>() ? "" : at + ": false schema";
  const json& s = resolve(doc, schema_in);
  const std::string where = at.empty() ? "/" : at;
  if (s.contains("type")) {
    const json& t = s.at("type");
    bool ok = false;
    if (t.is_string()) ok = is_type(v, t.get<std::string>());
    for (const auto& x : t.is_array() ? t : json::array()) ok = ok || is_type(v, x.get<std::string>());
    if (!ok) return where + ": is " + std::string(v.type_name()) + ", not " + t.dump();
  }
  if (s.contains("const") && v != s.at("const")) return where + ": is " + v.dump() + ", not " + s.at("const").dump();
  if (s.contains("enum")) {
    const auto& e = s.at("enum");
    if (std::find(e.begin(), e.end(), v) == e.end()) return where + ": " + v.dump() + " is not in " + e.dump();
  }
  if (v.is_number()) {
    const double x = v.get<double>();
    if (s.contains("minimum") && x < s.at("minimum").get<double>()) return where + ": " + v.dump() + " < minimum";
    if (s.contains("maximum") && x > s.at("maximum").get<double>()) return where + ": " + v.dump() + " > maximum";
    if (s.contains("exclusiveMinimum") && x <= s.at("exclusiveMinimum").get<double>())
      return where + ": " + v.dump() + " <= exclusiveMinimum";
    if (s.contains("exclusiveMaximum") && x >= s.at("exclusiveMaximum").get<double>())
      return where + ": " + v.dump() + " >= exclusiveMaximum";
  }
  if (v.is_string() && s.contains("pattern") &&
      !std::regex_search(v.get<std::string>(), std::regex(s.at("pattern").get<std::string>())))
    return where + ": '" + v.get<std::string>() + "' does not match " + s.at("pattern").get<std::string>();
  if (v.is_array()) {
    if (s.contains("minItems") && v.size() < s.at("minItems").get<std::size_t>()) return where + ": too few items";
    if (s.contains("maxItems") && v.size() > s.at("maxItems").get<std::size_t>()) return where + ": too many items";
    if (s.contains("items"))
      for (std::size_t i = 0; i < v.size(); ++i)
        if (auto e = check(doc, s.at("items"), v[i], at + "/" + std::to_string(i), depth + 1); !e.empty()) return e;
  }
  if (v.is_object()) {
    for (const auto& r : s.value("required", json::array()))
      if (!v.contains(r.get<std::string>())) return where + ": lacks the required '" + r.get<std::string>() + "'";
    if (s.contains("maxProperties") && v.size() > s.at("maxProperties").get<std::size_t>())
      return where + ": too many properties";
    const json props = s.value("properties", json::object());
    for (const auto& [k, x] : v.items()) {
      if (props.contains(k)) {
        if (auto e = check(doc, props.at(k), x, at + "/" + k, depth + 1); !e.empty()) return e;
      } else if (s.contains("additionalProperties")) {
        if (auto e = check(doc, s.at("additionalProperties"), x, at + "/" + k, depth + 1); !e.empty())
          return where + ": '" + k + "' is not allowed (" + e + ")";
      }
    }
  }
  for (const auto& sub : s.value("allOf", json::array()))
    if (auto e = check(doc, sub, v, at, depth + 1); !e.empty()) return e;
  if (s.contains("anyOf")) {
    std::string why;
    bool any = false;
    for (const auto& sub : s.at("anyOf")) {
      const auto e = check(doc, sub, v, at, depth + 1);
      any = any || e.empty();
      why += " [" + e + "]";
    }
    if (!any) return where + ": matches no anyOf schema:" + why;
  }
  if (s.contains("oneOf")) {
    std::string why;
    int n = 0;
    for (const auto& sub : s.at("oneOf")) {
      const auto e = check(doc, sub, v, at, depth + 1);
      n += e.empty() ? 1 : 0;
      why += " [" + e + "]";
    }
    if (n != 1) return where + ": matches " + std::to_string(n) + " oneOf schemas, not 1:" + why;
  }
  if (s.contains("not") && check(doc, s.at("not"), v, at, depth + 1).empty()) return where + ": matches a 'not' schema";
  if (s.contains("if")) {
    const bool cond = check(doc, s.at("if"), v, at, depth + 1).empty();
    const char* branch = cond ? "then" : "else";
    if (s.contains(branch))
      if (auto e = check(doc, s.at(branch), v, at, depth + 1); !e.empty()) return e;
  }
  return "";
}

/// Every "$ref" under `node`, with where it is.
void collect_refs(const json& node, const std::string& at, std::vector<std::pair<std::string, std::string>>& out) {
  if (node.is_object()) {
    for (const auto& [k, v] : node.items()) {
      if (k == "$ref" && v.is_string()) out.emplace_back(at, v.get<std::string>());
      collect_refs(v, at + "/" + k, out);
    }
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) collect_refs(node[i], at + "/" + std::to_string(i), out);
  }
}

std::string media_type(const std::string& content_type) {
  std::string t = content_type.substr(0, content_type.find(';'));
  while (!t.empty() && t.back() == ' ') t.pop_back();
  return lower(t);
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::filesystem::path fresh_db(const std::string& name) {
  const auto p = scratch_dir() / name;
  for (const char* suffix : {"", "-wal", "-shm", ".log"}) std::filesystem::remove(p.string() + suffix);
  return p;
}

std::string replace_id(std::string pattern, const std::string& id) {
  const auto at = pattern.find("{id}");
  if (at != std::string::npos) pattern.replace(at, 4, id);
  // The aircraft of a base mission (a team of one).
  if (const auto a = pattern.find("{agent}"); a != std::string::npos) pattern.replace(a, 7, "uav1");
  return pattern;
}

}  // namespace

TEST_CASE("openapi: the document is OpenAPI 3.1.0 and every operation has a unique operationId, a summary and tags") {
  const json& doc = document();
  REQUIRE(doc.at("openapi") == "3.1.0");
  REQUIRE(doc.at("info").contains("title"));
  REQUIRE(doc.at("info").contains("version"));
  REQUIRE(doc.at("components").at("securitySchemes").at("bearer").at("scheme") == "bearer");
  REQUIRE(doc.at("security") == json::array({{{"bearer", json::array()}}}));
  std::set<std::string> ids;
  std::set<std::string> tags;
  for (const auto& t : doc.at("tags")) tags.insert(t.at("name").get<std::string>());
  for (const auto& [method, path] : documented_operations(doc)) {
    INFO(method << " " << path);
    const json& op = doc.at("paths").at(path).at(lower(method));
    REQUIRE(op.contains("operationId"));
    const std::string id = op.at("operationId").get<std::string>();
    CHECK(!id.empty());
    CHECK(ids.insert(id).second);
    CHECK(!op.value("summary", "").empty());
    REQUIRE(op.contains("tags"));
    CHECK(!op.at("tags").empty());
    for (const auto& t : op.at("tags")) CHECK(tags.count(t.get<std::string>()) == 1);
    CHECK(!op.at("responses").empty());
  }
  CHECK(ids.size() == documented_operations(doc).size());
  // Embedded in a raw string literal: the delimiter must not occur in it.
  CHECK(std::string(unisat::api::openapi_document()).find(")unisat_json\"") == std::string::npos);
}

TEST_CASE("openapi: the document's paths and methods are exactly the router's routes") {
  const json& doc = document();
  const auto routes = real_routes();
  REQUIRE(!routes.empty());
  std::set<Operation> from_routes;
  for (const auto& r : routes) from_routes.insert(operation_of(r));
  const auto from_doc = documented_operations(doc);
  for (const auto& [m, p] : from_routes) {
    INFO("route " << m << " " << p << " is not in the document");
    CHECK(from_doc.count({m, p}) == 1);
  }
  for (const auto& [m, p] : from_doc) {
    INFO("documented " << m << " " << p << " is not a route");
    CHECK(from_routes.count({m, p}) == 1);
  }
  // The WebSocket endpoint is documented with 101 Switching Protocols.
  for (const auto& r : routes)
    if (r.method == "WS") CHECK(doc.at("paths").at(r.pattern).at("get").at("responses").contains("101"));
}

TEST_CASE("openapi: each operation's security and stated least role are the route table's") {
  const json& doc = document();
  for (const auto& r : real_routes()) {
    const auto [method, path] = operation_of(r);
    INFO(method << " " << path << " (role " << unisat::api::role_name(r.role) << ")");
    const json& op = doc.at("paths").at(path).at(lower(method));
    const std::string desc = op.value("description", "");
    if (r.role == unisat::api::Role::None) {
      REQUIRE(op.contains("security"));
      CHECK(op.at("security") == json::array());
      CHECK(!op.at("responses").contains("401"));
    } else {
      CHECK(!op.contains("security"));  // the global bearer requirement
      CHECK(desc.find(std::string("Least role: **") + unisat::api::role_name(r.role) + "**") != std::string::npos);
      CHECK(op.at("responses").contains("401"));
      CHECK(op.at("responses").contains("403"));
    }
  }
}

TEST_CASE("openapi: every reference resolves and every error response is a Problem as application/problem+json") {
  const json& doc = document();
  std::vector<std::pair<std::string, std::string>> refs;
  collect_refs(doc, "", refs);
  REQUIRE(!refs.empty());
  for (const auto& [at, ref] : refs) {
    INFO(at << ": " << ref);
    REQUIRE(ref.rfind("#/", 0) == 0);
    CHECK(doc.contains(json::json_pointer(ref.substr(1))));
  }
  for (const auto& [method, path] : documented_operations(doc)) {
    const json& op = doc.at("paths").at(path).at(lower(method));
    for (const auto& [code, resp_ref] : op.at("responses").items()) {
      INFO(method << " " << path << " " << code);
      const json& resp = resolve(doc, resp_ref);
      CHECK(!resp.value("description", "").empty());
      if (code == "default" || code[0] == '4' || code[0] == '5') {
        REQUIRE(resp.contains("content"));
        CHECK(resp.at("content").size() == 1);
        REQUIRE(resp.at("content").contains("application/problem+json"));
        CHECK(resp.at("content").at("application/problem+json").at("schema") ==
              json{{"$ref", "#/components/schemas/Problem"}});
      }
    }
  }
}

TEST_CASE("openapi: redocly lint passes on the document the server serves without errors or warnings") {
  const std::string redocly = UNISAT_SOURCE_DIR "/web/node_modules/.bin/redocly";
  if (!std::filesystem::exists(redocly))
    FAIL(redocly << " is missing: run `make setup` (it runs npm ci in web/) to install the OpenAPI linter");
  const auto dir = scratch_dir();
  const auto file = write_scratch("openapi.json", unisat::api::openapi_document());
  const auto out = dir / "redocly.out";
  // From the scratch folder, so that no stray redocly.yaml is picked up; no telemetry.
  const std::string cmd = "cd " + shell_quote(dir.string()) +
                          " && REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true " + shell_quote(redocly) +
                          " lint --format stylish " + shell_quote(file.string()) + " >" +
                          shell_quote(out.string()) + " 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const std::string output = slurp(out);
  INFO("redocly lint output:\n" << output);
  REQUIRE(code == 0);
  CHECK(output.find("Your API description is valid") != std::string::npos);
  CHECK(output.find("You have ") == std::string::npos);  // "You have N warnings."
}

TEST_CASE("openapi: every documented route of a real server answers a documented status and media type and schema, and /metrics labels it by its own route") {
  const json& doc = document();
  ServerProcess server(fresh_db("openapi_server.db"));
  HttpClient c(server.port());
  const std::map<std::string, std::string> json_type{{"Content-Type", "application/json"}};

  const std::string create_body = R"({"scenario": "base", "seed": 1, "speed": 0})";
  const auto created = c.request("POST", "/api/v1/missions", create_body, json_type);
  INFO(created.body);
  REQUIRE(created.status == 201);
  const std::string id = created.json().at("id").get<std::string>();

  // State-dependent requests in an order where most of them succeed: a step first (draft ->
  // paused, one tick, so that the views and particles have data), start (409: paused), resume,
  // pause, stop, and the delete last.
  const std::string m = "/api/v1/missions/{id}";
  const std::vector<Operation> order = {
      {"GET", "/"},
      {"GET", "/healthz"},
      {"GET", "/readyz"},
      {"GET", "/metrics"},
      {"GET", "/api/v1/openapi.json"},
      {"GET", "/api/v1/scenarios"},
      {"POST", "/api/v1/missions"},
      {"GET", "/api/v1/missions"},
      {"GET", m},
      {"POST", m + "/step"},
      {"GET", m + "/belief"},
      {"GET", m + "/tracks"},
      {"GET", m + "/plan"},
      {"GET", m + "/ticks"},
      {"GET", m + "/particles"},
      {"GET", m + "/export"},
      {"POST", "/api/v1/missions/import"},
      {"GET", m + "/tracks.csv"},
      {"POST", m + "/rerun"},
      {"GET", m + "/replay"},
      {"POST", m + "/start"},
      {"POST", m + "/resume"},
      {"POST", m + "/pause"},
      {"POST", m + "/stop"},
      {"POST", m + "/scans"},
      {"POST", m + "/pose"},
      {"GET", m + "/autopilot"},
      {"PUT", m + "/autopilot/{agent}"},
      {"POST", m + "/autopilot/{agent}/report"},
      {"GET", m + "/stream"},
  };
  const auto documented = documented_operations(doc);
  std::vector<Operation> plan;
  for (const auto& o : order)
    if (documented.count(o)) plan.push_back(o);
  for (const auto& o : documented)
    if (std::find(plan.begin(), plan.end(), o) == plan.end() && o != Operation{"DELETE", m}) plan.push_back(o);
  if (documented.count({"DELETE", m})) plan.push_back({"DELETE", m});
  REQUIRE(plan.size() == documented.size());

  std::string exported;  // the export's answer is the import's body
  for (const auto& [method, pattern] : plan) {
    const json& op = doc.at("paths").at(pattern).at(lower(method));
    const std::string target = replace_id(pattern, id);
    const bool stream = pattern == m + "/stream" || pattern == m + "/replay";
    std::string body;
    std::map<std::string, std::string> headers;
    if (method == "POST" || method == "PUT") {
      body = pattern == "/api/v1/missions" ? create_body
             : pattern == m + "/scans"     ? R"({"t": 0, "agent": {"x": 1, "y": 1}})"
             : pattern == m + "/pose"      ? R"({"agent": "uav1", "pose": {"x": 1, "y": 1}})"
             : pattern == m + "/autopilot/{agent}" ? R"({"follow": true})"
             : pattern == m + "/autopilot/{agent}/report" ? R"({"link": "up"})"
             : pattern == "/api/v1/missions/import" && !exported.empty() ? exported
                                           : "{}";
      headers = json_type;
      // What we send is what the document describes.
      REQUIRE(op.contains("requestBody"));
      const json& schema = op.at("requestBody").at("content").at("application/json").at("schema");
      INFO("request body of " << method << " " << pattern << ": " << body);
      CHECK(check(doc, schema, json::parse(body), "") == "");
    }
    const auto r = c.request(method, target, body, headers);
    INFO(method << " " << target << " answered " << r.status << " " << r.header("content-type") << ": "
                << r.body.substr(0, 2000));
    if (pattern == m + "/export" && r.status == 200) exported = r.body;
    const json& responses = op.at("responses");
    CHECK(r.status != 405);
    if (stream) CHECK(r.status == 426);
    REQUIRE(responses.contains(std::to_string(r.status)));
    if (r.status == 404) {
      const std::string detail = r.json().value("detail", "");
      CHECK(detail.rfind("no such resource", 0) == std::string::npos);
      CHECK((detail.find("mission") != std::string::npos || detail.find("tick") != std::string::npos ||
             detail.find("tile") != std::string::npos));
    }
    const json& resp = resolve(doc, responses.at(std::to_string(r.status)));
    if (resp.contains("content")) {
      const std::string type = media_type(r.header("content-type"));
      REQUIRE(resp.at("content").contains(type));
      const json& media = resp.at("content").at(type);
      if (media.contains("schema") && (type == "application/json" || type == "application/problem+json")) {
        const json value = json::parse(r.body);
        CHECK(check(doc, media.at("schema"), value, "") == "");
      }
    }
    if (pattern == "/api/v1/openapi.json") CHECK(r.json() == doc);
    if (pattern == "/api/v1/missions" && method == "POST") CHECK(r.header("location").rfind("/api/v1/missions/", 0) == 0);

    if (stream) {
      // The upgrade itself: 101, then hello, the latest tick and its particle frame (the
      // replay: the first tick, its frame and its status), each one of the messages the
      // document describes.
      const json& messages = responses.at("101").at("x-messages");
      WsClient ws(server.port(), target + "?particles=16");
      std::vector<std::string> types;
      for (int i = 0; i < 3; ++i) {
        const auto msg = ws.read(10s);
        REQUIRE(msg);
        const json j = json::parse(*msg);
        types.push_back(j.value("type", ""));
        INFO("stream message: " << msg->substr(0, 2000));
        CHECK(check(doc, messages, j, "") == "");
      }
      if (pattern == m + "/stream") {
        CHECK(types == std::vector<std::string>{"hello", "tick", "particles"});
      } else {  // the replay's first tick and frame, and its status (events and frames are separate queues)
        std::sort(types.begin(), types.end());
        CHECK(types == std::vector<std::string>{"particles", "replay", "tick"});
        ws.send(R"({"type": "pause"})");
        const auto msg = ws.read(10s);
        REQUIRE(msg);
        CHECK(check(doc, responses.at("101").at("x-commands"), json::parse(R"({"type": "pause"})"), "") == "");
        CHECK(check(doc, messages, json::parse(*msg), "") == "");
        CHECK(json::parse(*msg).at("type") == "replay");  // one stored tick: it has ended already
      }
      ws.close();
    }
  }
  // /metrics labels each of those requests by the route that served it: one line per
  // operation walked, with its method and its own pattern (a plain GET of a WebSocket
  // endpoint too: 426), and no line names a route with a method the table does not pair it
  // with (POST /api/v1/missions/import was counted as /api/v1/missions/{id}).
  const auto metrics = c.get("/metrics");
  REQUIRE(metrics.status == 200);
  std::set<Operation> labelled;
  const std::regex line(R"re(^unisat_http_requests_total\{method="([A-Z]+)",route="([^"]*)",status="([0-9]+)"\} [0-9]+$)re");
  std::istringstream lines(metrics.body);
  for (std::string l; std::getline(lines, l);) {
    std::smatch mm;
    if (std::regex_match(l, mm, line)) labelled.insert({mm[1], mm[2]});
  }
  std::set<Operation> table;  // the router's own (method, pattern) pairs, WebSockets as GET
  for (const auto& r : real_routes()) table.insert({r.method == "WS" ? "GET" : r.method, r.pattern});
  for (const auto& o : plan) {
    INFO("no /metrics line for " << o.first << " " << o.second << ":\n" << metrics.body.substr(0, 6000));
    if (o == Operation{"GET", "/"})  // the web root's index.html, when the build has the app
      CHECK(labelled.count(o) + labelled.count({"GET", "static"}) >= 1);
    else
      CHECK(labelled.count(o) == 1);
  }
  for (const auto& o : labelled) {
    if (o.second == "static" || o.second == "unmatched" || o.second == "origin") continue;
    INFO("/metrics labels " << o.first << " " << o.second << ", which is no route of the table");
    CHECK(table.count(o) == 1);
  }
  CHECK(server.stop() == 0);
}

TEST_CASE("openapi: the statuses the transport answers to any request are documented on every operation, and a real server answers them") {
  // The front answers these before any route runs, whatever the operation: 400 a malformed
  // request, 413 a body over the limit, 414 a target over 8 KiB, 431 a header block over 16 KiB.
  const json& doc = document();
  for (const auto& [method, pattern] : documented_operations(doc)) {
    const json& responses = doc.at("paths").at(pattern).at(lower(method)).at("responses");
    for (const char* status : {"400", "413", "414", "431"}) {
      INFO(method << " " << pattern << " does not document " << status);
      CHECK(responses.contains(status));
    }
  }
  ServerProcess server(fresh_db("openapi_limits.db"));
  HttpClient c(server.port());
  const std::string long_query(20000, 'q');
  for (const auto& [method, pattern] : documented_operations(doc)) {
    const std::string target = replace_id(pattern, "m-none");
    INFO(method << " " << target);
    const auto too_long = c.request(method, target + "?q=" + long_query, "", {});
    CHECK(too_long.status == 414);
    CHECK(too_long.header("content-type") == "application/problem+json");
    const auto too_big = c.request(method, target, "", {{"X-Padding", std::string(17 << 10, 'h')}});
    CHECK(too_big.status == 431);
  }
  // A target of 9 KiB whose header block fits 16 KiB is still too long.
  CHECK(c.get("/api/v1/missions?q=" + std::string(9 << 10, 'q')).status == 414);
  // A long header block with a short target is 431, as before.
  CHECK(c.request("GET", "/healthz", "", {{"X-Padding", std::string(17 << 10, 'h')}}).status == 431);
  CHECK(c.get("/healthz").status == 200);
  CHECK(server.stop() == 0);
}

TEST_CASE("openapi: every documented operation of a real server, asked with each role, admits exactly its least role and above") {
  const json& doc = document();
  const auto tokens = write_scratch("roles_tokens.json", R"({"tokens": [
    {"name": "watch", "token": "viewer-token-0123456789", "role": "viewer"},
    {"name": "ops", "token": "operator-token-0123456789", "role": "operator"},
    {"name": "boss", "token": "admin-token-0123456789ab", "role": "admin"}]})");
  ServerProcess server(fresh_db("openapi_roles.db"), {"--tokens", tokens.string()});
  const std::vector<std::pair<std::string, std::string>> roles = {
      {"none", ""},
      {"viewer", "viewer-token-0123456789"},
      {"operator", "operator-token-0123456789"},
      {"admin", "admin-token-0123456789ab"}};
  const auto rank = [&roles](const std::string& name) {
    for (std::size_t i = 0; i < roles.size(); ++i)
      if (roles[i].first == name) return static_cast<int>(i);
    FAIL("unknown role " << name);
    return -1;
  };
  const auto headers_for = [](const std::string& token) {
    std::map<std::string, std::string> h{{"Content-Type", "application/json"}};
    if (!token.empty()) h["Authorization"] = "Bearer " + token;
    return h;
  };
  HttpClient admin(server.port());
  const auto created = admin.request("POST", "/api/v1/missions", R"({"scenario": "base", "seed": 1, "speed": 0})",
                                     headers_for(roles[3].second));
  REQUIRE(created.status == 201);
  const std::string id = created.json().at("id").get<std::string>();

  // The least role of each operation as the document states it: "security": [] is public,
  // otherwise its description's "Least role: **R**".
  std::vector<std::pair<Operation, int>> ops;
  for (const auto& o : documented_operations(doc)) {
    const json& op = doc.at("paths").at(o.second).at(lower(o.first));
    int least = 0;
    if (!(op.contains("security") && op.at("security") == json::array())) {
      const std::string desc = op.value("description", "");
      const auto at = desc.find("Least role: **");
      INFO(o.first << " " << o.second << ": " << desc);
      REQUIRE(at != std::string::npos);
      const auto from = at + 14;
      least = rank(desc.substr(from, desc.find("**", from) - from));
      REQUIRE(least >= 1);
    }
    ops.push_back({o, least});
  }
  // The delete last, so every other request finds the mission.
  std::stable_partition(ops.begin(), ops.end(), [](const auto& p) { return p.first.first != "DELETE"; });
  REQUIRE(ops.size() >= 20);

  int refused = 0, admitted = 0;
  for (int role = 0; role < static_cast<int>(roles.size()); ++role) {
    for (const auto& [o, least] : ops) {
      const auto& [method, pattern] = o;
      const bool ws = doc.at("paths").at(pattern).at(lower(method)).at("responses").contains("101");
      auto headers = headers_for(roles[role].second);
      if (ws) {
        headers["Connection"] = "Upgrade";
        headers["Upgrade"] = "websocket";
        headers["Sec-WebSocket-Version"] = "13";
        headers["Sec-WebSocket-Key"] = "dGhlIHNhbXBsZSBub25jZQ==";
      }
      const std::string body = method == "POST" ? "{}" : "";
      HttpClient c(server.port());  // a fresh connection: an accepted upgrade ends its HTTP life
      const auto r = c.request(method, replace_id(pattern, id), body, headers);
      INFO(method << " " << pattern << " as " << roles[role].first << " (least " << roles[least].first
                  << ") answered " << r.status << ": " << r.body.substr(0, 300));
      if (role < least) {
        CHECK(r.status == (role == 0 ? 401 : 403));
        CHECK(media_type(r.header("content-type")) == "application/problem+json");
        if (role == 0) CHECK(r.header("www-authenticate").rfind("Bearer", 0) == 0);
        ++refused;
      } else {
        CHECK(r.status != 401);
        CHECK(r.status != 403);
        CHECK(r.status < 500);
        if (ws) CHECK(r.status == 101);
        ++admitted;
      }
    }
  }
  CHECK(refused > 0);
  CHECK(admitted > 0);
  CHECK(server.stop() == 0);
}
