// The REST API and the WebSocket stream under /api/v1, bound to a MissionService:
// request parsing and validation (body, query, content type), then the service's answer in
// the wire format. See the OpenAPI document (api/routes/openapi.json, served at
// /api/v1/openapi.json) for every route, and docs/api.md for the conventions.
#pragma once

#include <cstddef>
#include <string>

#include "api/routes/mission_service.h"
#include "api/routes/router.h"

namespace unisat::api {

/// Deepest JSON nesting a request body may have (deeper bodies are 400 before any parse
/// result exists, so nothing recursive ever sees them).
inline constexpr int kMaxJsonDepth = 64;
/// The import route (POST), which takes bodies larger than the others (server/cli/cli_serve.cpp).
inline constexpr const char* kImportPath = "/api/v1/missions/import";

/// Parses a request body as JSON: nullopt and `err` filled (400 malformed, 415 wrong media
/// type) when it is not acceptable.
std::optional<nlohmann::json> parse_body(const HttpRequest& req, HttpResponse& err);

/// Adds every /api/v1 route (and / and /api/v1/openapi.json) to `router`.
void add_mission_routes(Router& router, MissionService& service);

/// The OpenAPI 3.1 document (embedded from api/routes/openapi.json at build time).
const char* openapi_document();

/// The page served at /api/v1 (and at / when the server has no web app): every route of `router`.
std::string index_page(const Router& router);

}  // namespace unisat::api
