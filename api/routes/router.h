// Routes of the REST API and the WebSocket endpoints: a method and a path pattern
// ("/api/v1/missions/{id}/start") with the least role allowed, matched segment by segment.
// The route table is also what the OpenAPI document and the index page are checked against.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "api/routes/http_message.h"
#include "api/routes/ws_connection.h"

namespace unisat::api {

/// Values of the {name} segments of the matched pattern.
using PathParams = std::map<std::string, std::string>;

struct RouteInfo {
  std::string method;   ///< "GET", "POST", "DELETE"; "WS" for a WebSocket endpoint
  std::string pattern;  ///< "/api/v1/missions/{id}"
  Role role = Role::Viewer;
  std::string summary;
};

class Router {
 public:
  using Handler = std::function<void(const HttpRequest&, const PathParams&, Responder)>;
  using WsHandler = std::function<WsUpgrade(const HttpRequest&, const PathParams&)>;

  void add(const std::string& method, const std::string& pattern, Role role, std::string summary, Handler h);
  void add_ws(const std::string& pattern, Role role, std::string summary, WsHandler h);

  /// Answers through `respond`: 404 for an unknown path, 405 (with Allow) for a known path
  /// with another method, 401 without a valid token and 403 with a token of a lesser role,
  /// otherwise the handler's answer. A WebSocket-only path asked over plain HTTP is 426.
  void dispatch(const HttpRequest& req, Responder respond) const;
  WsUpgrade upgrade(const HttpRequest& req) const;
  /// The pattern of the route that dispatch() answers `req` with, for metrics: the route
  /// whose path and method match (HEAD as GET), else (405, 426) the first whose path
  /// matches, else "" (404).
  std::string route_of(const HttpRequest& req) const;

  std::vector<RouteInfo> routes() const;

 private:
  struct Route {
    RouteInfo info;
    std::vector<std::string> segments;
    Handler handler;
    WsHandler ws;
  };
  static bool match(const Route& r, const std::vector<std::string>& segs, PathParams& params);
  static std::vector<std::string> split(const std::string& path);
  std::vector<Route> routes_;
};

const char* role_name(Role r);

}  // namespace unisat::api
