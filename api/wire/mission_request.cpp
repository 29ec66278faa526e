#include "api/wire/mission_request.h"

#include <algorithm>
#include <cstdio>

#include "api/formats/tracks_geojson.h"
#include "api/wire/json_reader.h"
#include "api/wire/scenario_json.h"
#include "engine/models/workspace.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;
using json_reader::Bad;
using json_reader::fail;
using json_reader::Object;

const std::vector<std::string> kServerKeys{"source", "planner", "planner_params", "seed", "speed", "scenario_name",
                                          "rerun_of", "origin", "autopilots"};
constexpr double kEdgeToleranceM = 1e-3;  // how far south or west of the origin a search area's vertex may be
constexpr std::uint64_t kMaxSeed = 1ull << 53;  // exact in a JSON double

std::uint64_t read_seed(const json& v, const std::string& at) {
  if (v.is_number_unsigned()) {
    const auto s = v.get<std::uint64_t>();
    if (s <= kMaxSeed) return s;
  } else if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(v.get<std::int64_t>());
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (d >= 0 && d <= static_cast<double>(kMaxSeed) && d == static_cast<double>(static_cast<std::uint64_t>(d)))
      return static_cast<std::uint64_t>(d);
  }
  fail(at, "must be an integer in 0..9007199254740992");
}

double read_speed(const json& v, const std::string& at) {
  const double s = json_reader::num(v, at);
  if (s < 0 || s > kMaxSpeed) fail(at, "must be a number in 0..1000 (ticks per second; 0 = as fast as possible)");
  return s;
}

std::string read_planner(const json& v, const std::string& at) {
  std::string p = json_reader::str(v, at);
  const auto& names = planner_names();
  if (std::find(names.begin(), names.end(), p) == names.end())
    fail(at, "must be one of " + planner_names_text());
  return p;
}

PlannerParams read_planner_params(const json& v, const std::string& at) {
  const Object o(v, at, {"horizon", "sample_interval", "replan_interval", "grid_cell", "lane_spacing", "reward",
                         "tree_depth", "tree_beam"});
  PlannerParams p;
  p.threads = 0;
  o.opt("horizon", p.horizon, json_reader::integer);
  o.opt("sample_interval", p.sample_interval, json_reader::integer);
  o.opt("replan_interval", p.replan_interval, json_reader::integer);
  o.opt("grid_cell", p.grid_cell_m, json_reader::num);
  o.opt("lane_spacing", p.lane_spacing_m, json_reader::num);
  o.opt("reward", p.reward, [](const json& x, const std::string& ptr) -> std::optional<UnisatReward> {
    const std::string s = json_reader::str(x, ptr);
    if (s == "information") return UnisatReward::Information;
    if (s == "posterior_entropy") return UnisatReward::PosteriorEntropy;
    fail(ptr, "must be information or posterior_entropy");
  });
  o.opt("tree_depth", p.tree_depth, json_reader::integer);
  o.opt("tree_beam", p.tree_beam, json_reader::integer);
  if (auto e = p.validate()) throw Bad{e->prefixed(at)};
  return p;
}

/// The server fields common to both forms.
void read_server_fields(const json& j, MissionRequest& r) {
  if (auto it = j.find("planner"); it != j.end()) r.planner = read_planner(*it, "/planner");
  if (auto it = j.find("planner_params"); it != j.end()) r.planner_params = read_planner_params(*it, "/planner_params");
  if (auto it = j.find("seed"); it != j.end()) r.seed = read_seed(*it, "/seed");
  if (auto it = j.find("speed"); it != j.end()) r.speed = read_speed(*it, "/speed");
  if (auto it = j.find("origin"); it != j.end()) {
    auto o = geo_origin_from_json(*it, "/origin");
    if (auto* e = std::get_if<ParamError>(&o)) throw Bad{*e};
    r.origin = std::get<GeoOrigin>(o);
  }
}

MissionRequest read_builtin(const json& j) {
  const Object o(j, "", {"scenario", "seed", "planner", "planner_params", "speed", "name", "source", "origin"},
                 {}, "is not allowed with \"scenario\" (a built-in scenario is used as it is)");
  MissionRequest r;
  r.scenario_name = o.req("scenario", json_reader::str);
  if (auto it = j.find("source"); it != j.end() && json_reader::str(*it, "/source") != "simulated")
    fail("/source", "a built-in scenario is simulated: must be \"simulated\"");
  const char* text = builtin_scenario_text(r.scenario_name);
  if (!text) {
    std::string known;
    for (const auto& n : builtin_scenario_names()) known += (known.empty() ? "" : ", ") + n;
    fail("/scenario", "must be a built-in scenario: one of " + known);
  }
  auto s = scenario_from_json(json::parse(text));
  if (auto* e = std::get_if<ParamError>(&s)) fail("/scenario", "built-in scenario is invalid: " + e->field + ": " + e->reason);
  r.scenario = std::get<Scenario>(std::move(s));
  if (auto it = j.find("name"); it != j.end()) {
    r.scenario.name = json_reader::name(*it, "/name");
    r.scenario.mission.name = r.scenario.name;
  }
  read_server_fields(j, r);
  return r;
}

std::string metres(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f m", x);
  return buf;
}

/// "search_area" (a GeoJSON polygon) becomes workspace.boundary in `def`; the workspace's width
/// and height default to the area's extent, the origin to the area's south-west
/// corner, and the agent's start to the area's point nearest its bounding box's centre.
void apply_search_area(json& def) {
  const json area = def.at("search_area");
  def.erase("search_area");
  json& ws = def["workspace"];
  if (ws.is_null()) ws = json::object();
  if (!ws.is_object()) fail("/workspace", "must be an object");
  if (ws.contains("boundary"))
    fail("/search_area", "cannot be given with /workspace/boundary (both are the search area)");
  std::vector<std::array<double, 2>> v;
  if (auto it = def.find("origin"); it != def.end()) {
    auto o = geo_origin_from_json(*it, "/origin");
    if (auto* e = std::get_if<ParamError>(&o)) throw Bad{*e};
    auto r = search_area_from_geojson(std::get<GeoOrigin>(o), area);
    if (auto* e = std::get_if<ParamError>(&r)) throw Bad{e->prefixed("/search_area")};
    v = std::get<0>(std::move(r));
    for (auto& p : v) {
      // An origin on the area's edge gives coordinates like -1e-10 m there: a millimetre is kept.
      for (double& c : p)
        if (c < 0.0 && c >= -kEdgeToleranceM) c = 0.0;
      if (p[0] < 0.0 || p[1] < 0.0)
        fail("/search_area", "lies partly south or west of /origin (a vertex at x = " + metres(p[0]) +
                                 ", y = " + metres(p[1]) +
                                 "): /origin is the workspace's corner (0, 0); omit it to put it at the area's south-west corner");
    }
  } else {
    auto r = search_area_at_corner_from_geojson(area);
    if (auto* e = std::get_if<ParamError>(&r)) throw Bad{e->prefixed("/search_area")};
    SearchArea a = std::get<SearchArea>(std::move(r));
    def["origin"] = geo_origin_to_json(a.origin);
    v = std::move(a.vertices_m);
  }
  Workspace w;
  for (const auto& p : v) w.boundary_m.emplace_back(p[0], p[1]);
  const Workspace::Bounds b = w.bounds();
  auto side = [&](const char* key, double extent, const char* axis) {
    const auto it = ws.find(key);
    if (it == ws.end()) return extent;
    if (!it->is_number()) fail(std::string("/workspace/") + key, "must be a number");
    const double given = it->get<double>();
    if (given < extent)
      fail("/search_area", std::string("reaches ") + axis + " = " + metres(extent) + ", beyond /workspace/" + key +
                               " (" + metres(given) + ")");
    return given;
  };
  w.width_m = side("width", b.x_max, "x");
  w.height_m = side("height", b.y_max, "y");
  ws["width"] = w.width_m;
  ws["height"] = w.height_m;
  ws["boundary"] = v;
  // Every aircraft without a start starts at the area's point nearest its centre.
  const Vec2 c = w.clamp(Vec2((b.x_min + b.x_max) / 2.0, (b.y_min + b.y_max) / 2.0));
  const auto start_at_centre = [&](json& agent) {
    if (agent.is_object() && !agent.contains("start")) agent["start"] = {c.x(), c.y()};
  };
  if (const auto team = def.find("agents"); team != def.end()) {
    if (team->is_array())
      for (json& a : *team) start_at_centre(a);
  } else {
    json& agent = def["agent"];
    if (agent.is_null()) agent = json::object();
    start_at_centre(agent);
  }
}

MissionRequest read_definition(const json& j) {
  MissionRequest r;
  if (auto it = j.find("source"); it != j.end()) {
    const std::string s = json_reader::str(*it, "/source");
    if (s == "live")
      r.source = MissionSource::Live;
    else if (s != "simulated")
      fail("/source", "must be \"simulated\" or \"live\"");
  }
  if (r.source == MissionSource::Live) {
    for (const char* k : {"truth", "random_clusters", "random_start"})
      if (j.contains(k)) fail(std::string("/") + k, "is only for simulated missions (source \"live\" takes its scans from the API)");
  }
  json def = j;
  if (!def.contains("random_start")) def["random_start"] = false;
  if (def.contains("search_area")) apply_search_area(def);
  auto s = scenario_from_json(def, kServerKeys);
  if (auto* e = std::get_if<ParamError>(&s)) throw Bad{*e};
  r.scenario = std::get<Scenario>(std::move(s));
  if (auto it = j.find("scenario_name"); it != j.end()) r.scenario_name = json_reader::str(*it, "/scenario_name");
  if (auto it = j.find("rerun_of"); it != j.end()) r.rerun_of = json_reader::str(*it, "/rerun_of");
  read_server_fields(def, r);  // def: with the origin a search area put at its corner
  if (auto it = j.find("autopilots"); it != j.end()) {
    if (r.source != MissionSource::Live)
      fail("/autopilots", "is only for live missions (a simulated mission flies no aircraft)");
    if (!r.origin)
      fail("/autopilots", "needs the mission's origin: an autopilot flies latitude and longitude");
    auto a = autopilots_from_json(*it, r.scenario.mission, "/autopilots");
    if (auto* e = std::get_if<ParamError>(&a)) throw Bad{*e};
    r.autopilots = std::get<std::vector<AutopilotConfig>>(std::move(a));
  }
  return r;
}

}  // namespace

const char* source_name(MissionSource s) { return s == MissionSource::Live ? "live" : "simulated"; }

std::variant<MissionRequest, ParamError> mission_request_from_json(const json& j) {
  try {
    if (!j.is_object()) fail("", "must be an object (a mission definition or {\"scenario\": NAME})");
    MissionRequest r = j.contains("scenario") ? read_builtin(j) : read_definition(j);
    if (auto e = r.planner_params.validate_for(r.planner, r.scenario.mission)) throw Bad{e->prefixed("/planner_params")};
    return r;
  } catch (const Bad& b) {
    return b.error;
  }
}

json planner_params_to_json(const PlannerParams& p) {
  json j{{"horizon", p.horizon},
         {"sample_interval", p.sample_interval},
         {"replan_interval", p.replan_interval},
         {"grid_cell", p.grid_cell_m},
         {"lane_spacing", p.lane_spacing_m},
         {"tree_depth", p.tree_depth},
         {"tree_beam", p.tree_beam}};
  // Unset: the planner's own (planner.h); a definition that names one keeps it.
  if (p.reward) j["reward"] = *p.reward == UnisatReward::Information ? "information" : "posterior_entropy";
  return j;
}

std::variant<PlannerParams, ParamError> planner_params_from_json(const json& j, const std::string& at) {
  try {
    return read_planner_params(j, at);
  } catch (const Bad& b) {
    return b.error;
  }
}

json mission_request_to_json(const MissionRequest& r) {
  json j = scenario_to_json(r.scenario);
  if (r.source == MissionSource::Live) {
    j.erase("truth");
    j.erase("random_start");
  }
  j["source"] = source_name(r.source);
  j["planner"] = r.planner;
  j["planner_params"] = planner_params_to_json(r.planner_params);
  j["seed"] = r.seed;
  j["speed"] = r.speed;
  if (!r.scenario_name.empty()) j["scenario_name"] = r.scenario_name;
  if (!r.rerun_of.empty()) j["rerun_of"] = r.rerun_of;
  if (r.origin) j["origin"] = geo_origin_to_json(*r.origin);
  if (!r.autopilots.empty()) j["autopilots"] = autopilots_to_json(r.autopilots, r.scenario.mission);
  return j;
}

}  // namespace unisat::api
