// Route matching, methods, roles and the answers the router gives by itself.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "api/routes/router.h"

using namespace unisat::api;

namespace {

HttpResponse call(const Router& r, const std::string& method, const std::string& path, Role role = Role::Admin) {
  HttpRequest req;
  req.method = method;
  req.path = path;
  req.target = path;
  req.role = role;
  HttpResponse out;
  bool answered = false;
  r.dispatch(req, [&](HttpResponse resp) {
    out = std::move(resp);
    answered = true;
  });
  REQUIRE(answered);
  return out;
}

Router sample() {
  Router r;
  r.add("GET", "/api/v1/missions", Role::Viewer, "list", [](const HttpRequest&, const PathParams&, Responder done) {
    done(json_response(200, "\"list\""));
  });
  r.add("POST", "/api/v1/missions/{id}/start", Role::Operator, "start",
        [](const HttpRequest&, const PathParams& p, Responder done) { done(json_response(200, "\"" + p.at("id") + "\"")); });
  r.add("DELETE", "/api/v1/missions/{id}", Role::Admin, "delete",
        [](const HttpRequest&, const PathParams&, Responder done) { done(json_response(200, "{}")); });
  r.add_ws("/api/v1/missions/{id}/stream", Role::Viewer, "stream",
           [](const HttpRequest&, const PathParams&) -> WsUpgrade { return WsHandlers{}; });
  return r;
}

}  // namespace

TEST_CASE("paths match segment by segment and bind their parameters", "[router]") {
  const Router r = sample();
  CHECK(call(r, "GET", "/api/v1/missions").body == "\"list\"");
  CHECK(call(r, "POST", "/api/v1/missions/m-42/start").body == "\"m-42\"");
  CHECK(call(r, "GET", "/api/v1/missions/").status == 404);   // a trailing slash is another path
  CHECK(call(r, "GET", "/api/v1//missions").status == 404);
  CHECK(call(r, "GET", "/api/v1/missions/x/y/z").status == 404);
  CHECK(call(r, "HEAD", "/api/v1/missions").status == 200);
}

TEST_CASE("a known path with another method is 405 with Allow, and a WebSocket path over HTTP is 426", "[router]") {
  const Router r = sample();
  const auto wrong = call(r, "PUT", "/api/v1/missions");
  CHECK(wrong.status == 405);
  REQUIRE(wrong.headers.size() == 1);
  CHECK(wrong.headers[0].first == "Allow");
  CHECK(wrong.headers[0].second == "GET");
  CHECK(call(r, "GET", "/api/v1/missions/m-1/stream").status == 426);
  CHECK(wrong.content_type == "application/problem+json");
}

TEST_CASE("roles: none is 401 with a challenge, a lesser role is 403", "[router]") {
  const Router r = sample();
  const auto anon = call(r, "GET", "/api/v1/missions", Role::None);
  CHECK(anon.status == 401);
  CHECK(anon.headers.at(0).first == "WWW-Authenticate");
  CHECK(call(r, "POST", "/api/v1/missions/m/start", Role::Viewer).status == 403);
  CHECK(call(r, "POST", "/api/v1/missions/m/start", Role::Operator).status == 200);
  CHECK(call(r, "DELETE", "/api/v1/missions/m", Role::Operator).status == 403);
  CHECK(call(r, "DELETE", "/api/v1/missions/m", Role::Admin).status == 200);

  HttpRequest up;
  up.method = "GET";
  up.path = "/api/v1/missions/m/stream";
  up.role = Role::None;
  CHECK(std::get<HttpResponse>(r.upgrade(up)).status == 401);
  up.role = Role::Viewer;
  CHECK(std::holds_alternative<WsHandlers>(r.upgrade(up)));
  up.path = "/api/v1/missions";
  CHECK(std::get<HttpResponse>(r.upgrade(up)).status == 404);
}

TEST_CASE("the route table lists every route with its least role", "[router]") {
  const auto routes = sample().routes();
  REQUIRE(routes.size() == 4);
  CHECK(routes[3].method == "WS");
  CHECK(routes[1].pattern == "/api/v1/missions/{id}/start");
  CHECK(routes[1].role == Role::Operator);
  CHECK(std::string(role_name(Role::Admin)) == "admin");
}

TEST_CASE("route_of names the route dispatch answers with: the method counts, not the path alone", "[router]") {
  // As the real table has it: GET /missions/{id} before POST /missions/import, whose path it
  // also matches.
  Router r;
  auto ok = [](const HttpRequest&, const PathParams&, Responder done) { done(json_response(200, "{}")); };
  r.add("GET", "/api/v1/missions/{id}", Role::Viewer, "one", ok);
  r.add("DELETE", "/api/v1/missions/{id}", Role::Admin, "delete", ok);
  r.add("POST", "/api/v1/missions/import", Role::Operator, "import", ok);
  r.add_ws("/api/v1/missions/{id}/stream", Role::Viewer, "stream",
           [](const HttpRequest&, const PathParams&) -> WsUpgrade { return WsHandlers{}; });
  auto route = [&](const std::string& method, const std::string& path) {
    HttpRequest req;
    req.method = method;
    req.path = path;
    req.target = path;
    return r.route_of(req);
  };
  CHECK(route("POST", "/api/v1/missions/import") == "/api/v1/missions/import");
  CHECK(route("GET", "/api/v1/missions/import") == "/api/v1/missions/{id}");  // a mission named "import"
  CHECK(route("HEAD", "/api/v1/missions/m-1") == "/api/v1/missions/{id}");
  CHECK(route("DELETE", "/api/v1/missions/m-1") == "/api/v1/missions/{id}");
  CHECK(route("PUT", "/api/v1/missions/m-1") == "/api/v1/missions/{id}");         // 405 from that path
  CHECK(route("GET", "/api/v1/missions/m-1/stream") == "/api/v1/missions/{id}/stream");  // 426
  CHECK(route("GET", "/api/v1/missions/m-1/") == "");  // 404: not an exact path
  CHECK(route("GET", "/nothing") == "");
  CHECK(call(r, "POST", "/api/v1/missions/import").status == 200);
}
