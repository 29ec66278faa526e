#include "api/routes/basemap_routes.h"

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace unisat::api {
namespace {

using json = nlohmann::json;

bool coord(const std::string& s, int lo, long long hi, int& out) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < lo || v > hi) return false;
  out = v;
  return true;
}

std::string etag(const std::string& data) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
  for (unsigned char c : data) h = (h ^ c) * 1099511628211ULL;
  char buf[40];
  std::snprintf(buf, sizeof buf, "\"%016llx-%zx\"", static_cast<unsigned long long>(h), data.size());
  return buf;
}

void serve_tile(const BasemapService& b, const HttpRequest& req, const std::string& id, const PathParams& p,
                const Responder& respond) {
  int z = 0, x = 0, y = 0;
  if (!req.query.empty()) return respond(problem(422, "unknown query parameter '" + req.query.begin()->first + "'",
                                                 "?" + req.query.begin()->first));
  const bool ok = coord(p.at("z"), 0, 30, z) && coord(p.at("x"), 0, (1LL << z) - 1, x) &&
                  coord(p.at("y"), 0, (1LL << z) - 1, y);
  if (!ok)
    return respond(problem(404, "no tile at " + p.at("z") + "/" + p.at("x") + "/" + p.at("y") +
                                    ": z, x and y must be integers, 0 <= x, y < 2^z, z <= 30"));
  auto t = b.tile(id, z, x, y);
  if (!t)
    return respond(problem(404, "no tile at " + std::to_string(z) + "/" + std::to_string(x) + "/" + std::to_string(y) +
                                    (id.empty() ? std::string(" in any basemap") : " in basemap '" + id + "'")));
  HttpResponse r;
  const std::string tag = etag(t->data);
  r.headers.emplace_back("Cache-Control", kTileCacheControl);
  r.headers.emplace_back("ETag", tag);
  r.content_type = tile_media_type(t->format);
  if (req.header("if-none-match") == tag) {
    r.status = 304;
    return respond(std::move(r));
  }
  r.body = std::move(t->data);
  respond(std::move(r));
}

}  // namespace

std::string tile_media_type(const std::string& format) {
  if (format == "jpg") return "image/jpeg";
  if (format == "webp") return "image/webp";
  return "image/png";
}

void add_basemap_routes(Router& router, std::shared_ptr<const BasemapService> basemaps) {
  router.add("GET", "/api/v1/basemaps", Role::Viewer, "the offline basemaps (MBTiles) the server serves",
             [basemaps](const HttpRequest& req, const PathParams&, Responder respond) {
               if (!req.query.empty())
                 return respond(problem(422, "unknown query parameter '" + req.query.begin()->first + "'",
                                        "?" + req.query.begin()->first));
               json list = json::array();
               for (const BasemapInfo& b : basemaps->basemaps())
                 list.push_back({{"id", b.id},
                                 {"name", b.name},
                                 {"format", b.format},
                                 {"attribution", b.attribution},
                                 {"bounds", b.bounds},
                                 {"minzoom", b.minzoom},
                                 {"maxzoom", b.maxzoom},
                                 {"tiles", "/tiles/" + b.id + "/{z}/{x}/{y}"}});
               respond(json_response(200, json{{"basemaps", std::move(list)}, {"tiles", "/tiles/{z}/{x}/{y}"}}.dump()));
             });
  router.add("GET", "/tiles/{z}/{x}/{y}", Role::None, "a basemap tile (XYZ) from the first basemap that has it",
             [basemaps](const HttpRequest& req, const PathParams& p, Responder respond) {
               serve_tile(*basemaps, req, "", p, respond);
             });
  router.add("GET", "/tiles/{basemap}/{z}/{x}/{y}", Role::None, "a basemap tile (XYZ) of one basemap",
             [basemaps](const HttpRequest& req, const PathParams& p, Responder respond) {
               serve_tile(*basemaps, req, p.at("basemap"), p, respond);
             });
}

}  // namespace unisat::api
