#include "api/routes/geo_export.h"

#include <algorithm>
#include <cmath>

#include "api/formats/cot.h"
#include "api/formats/plan_files.h"
#include "api/formats/tracks_geojson.h"
#include "api/wire/tick_team.h"

namespace unisat::api {

std::optional<std::int64_t> tick_time_ms(const TickSnapshot& snap) {
  if (!snap.start_ms || !snap.tick.is_object() || !snap.tick.contains("t")) return std::nullopt;
  double dt_s = 1.0;
  if (const auto m = snap.definition.find("motion"); m != snap.definition.end() && m->is_object())
    dt_s = m->value("dt", 1.0);
  return *snap.start_ms + static_cast<std::int64_t>(std::llround(snap.tick.at("t").get<double>() * dt_s * 1000.0));
}

namespace {

/// The definition's origin, or the answer to give instead (409 without one).
std::variant<GeoOrigin, HttpResponse> stored_origin(const TickSnapshot& snap, const std::string& id) {
  const auto it = snap.definition.find("origin");
  if (it == snap.definition.end())
    return problem(409, "mission '" + id + "' has no geodetic origin: give \"origin\": {\"lat\", \"lon\", \"alt\"} in its "
                   "definition for GeoJSON, CoT and plan exports", "?format");
  auto parsed = geo_origin_from_json(*it, "/origin");
  if (auto* e = std::get_if<ParamError>(&parsed)) return problem(500, "the stored origin is invalid: " + e->reason);
  return std::get<GeoOrigin>(parsed);
}

}  // namespace

HttpResponse plan_file_export(const TickSnapshot& snap, const std::string& id, const std::string& format,
                              std::optional<double> alt_m, const std::string* agent) {
  auto found = stored_origin(snap, id);
  if (auto* r = std::get_if<HttpResponse>(&found)) return std::move(*r);
  const GeoOrigin origin = std::get<GeoOrigin>(found);
  const double alt = alt_m.value_or(origin.alt);
  if (!(alt > 0.0 && alt <= kMaxPlanAltM))
    return problem(422, "the flight altitude must be in (0, 10000] m above home: give ?alt=METRES (the mission's "
                   "origin.alt, the default, is " + std::to_string(origin.alt) + ")", "?alt");
  // The aircraft: ?agent=NAME, the first of the team without it.
  const auto team = snap.definition.find("agents");
  const bool is_team = team != snap.definition.end() && team->is_array();
  std::vector<std::string> names;
  if (is_team)
    for (const auto& a : *team) names.push_back(a.value("name", ""));
  else
    names.push_back("uav1");
  std::size_t which = 0;
  if (agent) {
    which = static_cast<std::size_t>(std::find(names.begin(), names.end(), *agent) - names.begin());
    if (which == names.size()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      return problem(422, "query parameter agent: the mission has no aircraft '" + *agent + "' (its aircraft: " + list + ")",
                     "?agent");
    }
  }
  if (snap.tick.is_null() || !snap.tick.contains("plan") || snap.tick.at("plan").is_null())
    return problem(409, "mission '" + id + "' has no plan yet: it has not made its first tick", "?format");
  const auto aircraft = tick_aircraft(snap.tick);
  if (which >= aircraft.size() || aircraft[which].plan->is_null())
    return problem(409, "mission '" + id + "' has no plan for that aircraft yet", "?agent");
  const nlohmann::json& plan = *aircraft[which].plan;
  HttpResponse r;
  std::string file = id;
  if (is_team) file += "-" + aircraft[which].name;
  if (format == "qgc") {
    double speed = 1.0;
    if (const auto a = snap.definition.find("agent"); a != snap.definition.end() && a->is_object())
      speed = a->value("speed", 1.0);
    else if (is_team)
      speed = (*team)[which].value("speed", 1.0);
    r.body = qgc_plan(origin, plan, alt, speed).dump(2);
    file += ".plan";
  } else {
    r.content_type = "text/plain; charset=utf-8";
    r.body = wpl_plan(origin, plan, alt);
    file += ".waypoints";
  }
  r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + file + "\"");
  return r;
}

HttpResponse geo_export(const TickSnapshot& snap, const std::string& id, GeoView view, const std::string& format,
                        std::int64_t now_ms) {
  auto found = stored_origin(snap, id);
  if (auto* r = std::get_if<HttpResponse>(&found)) return std::move(*r);
  const GeoOrigin origin = std::get<GeoOrigin>(found);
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
