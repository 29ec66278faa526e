#include "api/geo_export.h"

#include <cmath>

#include "api/cot.h"
#include "api/tracks_geojson.h"

namespace unisat::api {

std::optional<std::int64_t> tick_time_ms(const TickSnapshot& snap) {
  if (!snap.start_ms || !snap.tick.is_object() || !snap.tick.contains("t")) return std::nullopt;
  double dt_s = 1.0;
  if (const auto m = snap.definition.find("motion"); m != snap.definition.end() && m->is_object())
    dt_s = m->value("dt", 1.0);
  return *snap.start_ms + static_cast<std::int64_t>(std::llround(snap.tick.at("t").get<double>() * dt_s * 1000.0));
}

HttpResponse geo_export(const TickSnapshot& snap, const std::string& id, GeoView view, const std::string& format,
                        std::int64_t now_ms) {
  const auto it = snap.definition.find("origin");
  if (it == snap.definition.end())
    return problem(409, "mission '" + id + "' has no geodetic origin: give \"origin\": {\"lat\", \"lon\", \"alt\"} in its "
                   "definition for GeoJSON and CoT exports", "?format");
  auto parsed = geo_origin_from_json(*it, "/origin");
  if (auto* e = std::get_if<ParamError>(&parsed)) return problem(500, "the stored origin is invalid: " + e->reason);
  const GeoOrigin origin = std::get<GeoOrigin>(parsed);
  const nlohmann::json tick = snap.tick.is_null() ? nlohmann::json{{"estimates", nlohmann::json::array()}, {"plan", nullptr}}
                                                  : snap.tick;
  HttpResponse r;
  if (format == "cot") {
    r.content_type = kCotEventsMediaType;
    const auto name = snap.definition.find("name");
    const CotMission mission{id, name != snap.definition.end() && name->is_string() ? name->get<std::string>() : ""};
    r.body = cot_events(origin, tick, mission, tick_time_ms(snap).value_or(now_ms), kCotStaleSeconds);
    return r;
  }
  r.content_type = "application/geo+json";
  r.body = (view == GeoView::Tracks ? tracks_geojson(origin, tick, snap.definition) : plan_geojson(origin, tick)).dump();
  return r;
}

}  // namespace unisat::api
