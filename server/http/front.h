// What every request to `unisat serve` passes before (or instead of) a route: the role of its
// bearer token, the Origin check, the browser app's static files, the router, and the metrics
// and log lines of each answer. The HttpServer's two handlers call it; the fuzz target
// tests/fuzz/fuzz_http_front.cpp drives the same front through a real socket.
#pragma once

#include "api/routes/http_message.h"
#include "api/routes/router.h"
#include "api/routes/ws_connection.h"
#include "server/http/auth.h"
#include "server/http/origin_policy.h"
#include "server/http/static_files.h"
#include "server/telemetry/metrics.h"

namespace unisat::server {

struct Front {
  const TokenTable& tokens;
  const OriginPolicy& origins;
  const StaticFiles* web;  ///< nullptr: no browser app (unknown paths go to the router)
  const api::Router& router;
  Metrics& metrics;

  /// A plain HTTP request: 403 for a refused Origin, a static file, or the router's answer.
  void http(api::HttpRequest req, api::Responder respond) const;
  /// A WebSocket upgrade request: 403 for a refused Origin, else the router's upgrade.
  api::WsUpgrade upgrade(const api::HttpRequest& r) const;
};

}  // namespace unisat::server
