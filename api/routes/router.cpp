#include "api/routes/router.h"

#include <utility>

namespace unisat::api {

const char* role_name(Role r) {
  switch (r) {
    case Role::None: return "none";
    case Role::Viewer: return "viewer";
    case Role::Operator: return "operator";
    case Role::Admin: return "admin";
  }
  return "none";
}

std::vector<std::string> Router::split(const std::string& path) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '/') {
      ++i;
      continue;
    }
    const std::size_t j = path.find('/', i);
    out.push_back(path.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) break;
    i = j;
  }
  return out;
}

void Router::add(const std::string& method, const std::string& pattern, Role role, std::string summary, Handler h) {
  routes_.push_back(Route{{method, pattern, role, std::move(summary)}, split(pattern), std::move(h), {}});
}

void Router::add_ws(const std::string& pattern, Role role, std::string summary, WsHandler h) {
  routes_.push_back(Route{{"WS", pattern, role, std::move(summary)}, split(pattern), {}, std::move(h)});
}

bool Router::match(const Route& r, const std::vector<std::string>& segs, PathParams& params) {
  if (r.segments.size() != segs.size()) return false;
  PathParams p;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string& s = r.segments[i];
    if (s.size() > 2 && s.front() == '{' && s.back() == '}') {
      if (segs[i].empty()) return false;
      p[s.substr(1, s.size() - 2)] = segs[i];
    } else if (s != segs[i]) {
      return false;
    }
  }
  params = std::move(p);
  return true;
}

namespace {

/// Trailing slashes and empty segments are not the same resource: only such paths match.
bool exact_path(const std::string& path) {
  return !path.empty() && path.front() == '/' && (path.size() == 1 || path.back() != '/') &&
         path.find("//") == std::string::npos;
}

HttpResponse auth_problem(Role have, Role need) {
  if (have == Role::None) {
    HttpResponse r = problem(401, "a bearer token is required (Authorization: Bearer TOKEN)", "Authorization");
    r.headers.emplace_back("WWW-Authenticate", "Bearer");
    return r;
  }
  return problem(403, std::string("this needs the ") + role_name(need) + " role; the token has " + role_name(have),
                 "Authorization");
}

}  // namespace

void Router::dispatch(const HttpRequest& req, Responder respond) const {
  const auto segs = split(req.path);
  const bool exact = exact_path(req.path);
  std::string allow;
  bool ws_only = false;
  if (exact) {
    const std::string method = req.method == "HEAD" ? "GET" : req.method;
    for (const auto& r : routes_) {
      PathParams params;
      if (!match(r, segs, params)) continue;
      if (r.info.method == "WS") {
        ws_only = true;
        continue;
      }
      if (r.info.method != method) {
        if (allow.find(r.info.method) == std::string::npos) allow += (allow.empty() ? "" : ", ") + r.info.method;
        continue;
      }
      if (req.role < r.info.role) return respond(auth_problem(req.role, r.info.role));
      return r.handler(req, params, std::move(respond));
    }
  }
  if (!allow.empty()) {
    HttpResponse r = problem(405, "method " + req.method + " is not allowed here; allowed: " + allow);
    r.headers.emplace_back("Allow", allow);
    return respond(std::move(r));
  }
  if (ws_only) return respond(problem(426, "this is a WebSocket endpoint: send an Upgrade request"));
  respond(problem(404, "no such resource: " + req.path));
}

WsUpgrade Router::upgrade(const HttpRequest& req) const {
  const auto segs = split(req.path);
  for (const auto& r : routes_) {
    PathParams params;
    if (r.info.method != "WS" || !match(r, segs, params)) continue;
    if (req.method != "GET") return problem(405, "a WebSocket upgrade must be a GET");
    if (req.role < r.info.role) return auth_problem(req.role, r.info.role);
    return r.ws(req, params);
  }
  return problem(404, "no WebSocket endpoint at " + req.path);
}

std::string Router::route_of(const HttpRequest& req) const {
  // The route dispatch() gives the request to: the first whose path and method both match
  // (HEAD is GET's), as dispatch() picks it. Without one (a 405, or a plain GET of a
  // WebSocket endpoint: 426) the first route whose path matches, the one that answered. A
  // path alone is not enough: POST /api/v1/missions/import also matches GET
  // /api/v1/missions/{id}, which comes first in the table.
  if (!exact_path(req.path)) return "";  // dispatch() answers 404
  const auto segs = split(req.path);
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  const Route* by_path = nullptr;
  for (const auto& r : routes_) {
    PathParams params;
    if (!match(r, segs, params)) continue;
    if (r.info.method == method) return r.info.pattern;
    if (!by_path) by_path = &r;
  }
  return by_path ? by_path->info.pattern : "";
}

std::vector<RouteInfo> Router::routes() const {
  std::vector<RouteInfo> out;
  for (const auto& r : routes_) out.push_back(r.info);
  return out;
}

}  // namespace unisat::api
