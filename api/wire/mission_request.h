// The body of POST /api/v1/missions: a mission definition for the server, validated as a
// whole before anything is stored. Two forms:
//
//   {"scenario": "base", "seed": 3, "planner"?, "planner_params"?, "speed"?, "name"?}
//       a built-in scenario (api/wire/scenario_json.h), always simulated;
//   {<every field of the CLI's mission/scenario format>, "source": "simulated" | "live",
//    "planner"?, "planner_params"?, "seed"?, "speed"?}
//       a definition of one's own. "truth" (and "random_clusters") only with "simulated";
//       "random_start" defaults to false here (the agent starts at agent.start);
//       "scenario_name" (optional) records the built-in it came from, "rerun_of" (optional)
//       the mission it re-runs (POST /missions/{id}/rerun sets it).
//
// Server fields: "source" (default "simulated"), "planner" (default "unisat"; one of
// planner_names()), "planner_params": {"horizon", "sample_interval", "replan_interval",
// "grid_cell", "lane_spacing", "tree_depth", "tree_beam", "reward"?} (PlannerParams' defaults;
// "reward" "information" or "posterior_entropy", absent: the planner's own), "seed" (default 1, an integer in
// 0..2^53), "speed" (ticks per second of a simulated mission, 0 = as fast as possible,
// default 10; at most 1000), "origin" (optional {"lat", "lon", "alt"?}: the WGS84 point of
// local (0, 0, 0), for the GeoJSON and CoT exports; api/formats/geodetic.h), "search_area" (optional, a
// GeoJSON Polygon, or a Feature or FeatureCollection with one, in WGS84: becomes
// workspace.boundary in metres about "origin" (vertices up to 1 mm south or west of it are moved
// onto its axes), or about the area's south-west corner, which
// becomes the origin, when "origin" is not given; the workspace's width and height default to the
// area's extent and agent.start (every agents[i].start missing) to the area's point nearest its centre; not stored: the
// definition keeps the boundary and the origin), "autopilots" (optional, live missions with an
// origin: [{"agent"?, "link", "alt"?}], each aircraft's MAVLink link for the bridge;
// api/wire/autopilot_json.h).
// Errors name the field with a JSON pointer into the body ("/clusters/0/cardinality/2").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "api/formats/geodetic.h"
#include "api/wire/autopilot_json.h"
#include "engine/core/param_error.h"
#include "engine/planning/planner.h"
#include "engine/simulation/scenario.h"

namespace unisat::api {

enum class MissionSource { Simulated, Live };
const char* source_name(MissionSource s);

struct MissionRequest {
  Scenario scenario;          ///< mission + truth (live missions: truth unused)
  std::string scenario_name;  ///< the built-in's name, or ""
  MissionSource source = MissionSource::Simulated;
  std::string planner = "unisat";
  PlannerParams planner_params;
  std::uint64_t seed = 1;
  double speed = 10.0;
  std::string rerun_of;       ///< id of the mission this one re-runs, or ""
  std::optional<GeoOrigin> origin;  ///< geodetic origin of the local frame, when given
  std::vector<AutopilotConfig> autopilots;  ///< live missions' MAVLink links (api/wire/autopilot_json.h)
};

inline constexpr double kMaxSpeed = 1000.0;

std::variant<MissionRequest, ParamError> mission_request_from_json(const nlohmann::json& j);
/// The request with every default filled in, in the second form (a built-in keeps its
/// name as "scenario_name" beside the full definition); mission_request_from_json of it gives back
/// the same request. Stored as the mission's definition.
nlohmann::json mission_request_to_json(const MissionRequest& r);

/// {"horizon", "sample_interval", "replan_interval", "grid_cell", "lane_spacing"}; every field
/// optional; `at` prefixes error pointers.
std::variant<PlannerParams, ParamError> planner_params_from_json(const nlohmann::json& j, const std::string& at);
nlohmann::json planner_params_to_json(const PlannerParams& p);

}  // namespace unisat::api
