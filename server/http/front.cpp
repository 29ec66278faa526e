#include "server/http/front.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "server/telemetry/log_format.h"

namespace unisat::server {

void Front::http(api::HttpRequest req, api::Responder respond) const {
  const ScopedRequestId scoped_id(req.request_id);  // this thread's part only
  std::string who;
  req.role = tokens.role_of(req, &who);
  spdlog::debug("{} {} {} ({})", req.request_id, req.method, req.target, who);
  if (auto why = origins.refusal(req, false); !why.empty()) {
    api::HttpResponse r = api::problem(403, why);
    metrics.count_response(r.status);
    metrics.count_route(req.method, "origin", r.status);
    spdlog::warn("{} {} {}: refused: {}", req.request_id, req.method, req.target, why);
    return respond(std::move(r));
  }
  if (web && StaticFiles::handles(req)) {
    api::HttpResponse r = web->serve(req);
    metrics.count_response(r.status);
    metrics.count_route(req.method, "static", r.status);
    return respond(std::move(r));
  }
  std::string route = router.route_of(req);
  if (route.empty()) route = "unmatched";
  router.dispatch(req, [&m = metrics, respond = std::move(respond), id = req.request_id, method = req.method,
                        route = std::move(route)](api::HttpResponse r) {
    m.count_response(r.status);
    m.count_route(method, route, r.status);
    if (r.status >= 500) spdlog::warn("{} answered {}", id, r.status);
    respond(std::move(r));
  });
}

api::WsUpgrade Front::upgrade(const api::HttpRequest& r) const {
  api::HttpRequest req = r;
  const ScopedRequestId scoped_id(req.request_id);
  if (auto why = origins.refusal(req, true); !why.empty()) {
    spdlog::warn("{} WebSocket {}: refused: {}", req.request_id, req.target, why);
    return api::WsUpgrade(api::problem(403, why));
  }
  req.role = tokens.role_of(req);
  spdlog::debug("{} WebSocket {}", req.request_id, req.target);
  return router.upgrade(req);
}

}  // namespace unisat::server
