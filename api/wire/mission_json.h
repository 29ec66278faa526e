// Wire format of the mission definition and of scans: strict conversion between JSON and the
// engine's parameter structs. Every error names the offending field with a JSON pointer into
// the input ("/clusters/0/cardinality/2") and says what is wrong in plain English.
//
// Mission JSON (every field but `workspace` and `clusters` defaults to the engine struct's
// default; a cluster needs `spatial` and `cardinality`, its `name` defaults to "cluster<i>"):
//   {"name", "workspace": {"width", "height", "boundary"?: [[x, y], ...] (a simple polygon
//    inside the rectangle: the search area; without it, the whole rectangle)},
//    "clusters": [{"name", "spatial": {...}, "cardinality": [p0, p1, ...]}],
//    "motion": {"model": "random_walk" | "near_constant_velocity", "sigma", "dt",
//    "velocity_sigma"}, "survival" (P_S of found objects), "prior_survival" (P_S of objects
//    expected, not yet found; default: "survival"), "sensor": {"p_d", "r_in", "r_out", "sigma", "clutter_rate"},
//    "birth": {"enabled", "rule", "r_b", "lambda_b", "sigma"}, "agent": {"start": [x, y], "speed", "headings"}
//    (a team of one) or "agents": [{"name", "start", "speed", "headings", "sensor"?: {...}}]
//    (a team of 1..8 sharing the one belief; names unique, default "uav<i>"; an agent without a
//    sensor has the mission's), not both,
//    "filter": {"particles", "max_hypotheses", "association": "gibbs" | "murty",
//               "prune_threshold", "gm_threshold", "resample_ess_ratio", "entropy_cell"},
//    "duration"}
// Spatial densities (all fields required except grid `origin` [0, 0], `cell` 10 and
// mixture component `weight` 1):
//   {"type": "gaussian", "mean": [x, y], "cov": [[a, b], [c, d]]}
//   {"type": "uniform_polygon", "vertices": [[x, y], ...]}
//   {"type": "grid", "origin": [x, y], "cell": c, "weights": [[...], ...]}
//   {"type": "mixture", "components": [{"weight": w, "spatial": {...}}, ...]}
// Integer fields accept integral numbers only (1000 or 1000.0, not 1.5) within int range.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "engine/models/mission.h"
#include "engine/core/param_error.h"

namespace unisat::api {

/// Most clusters a mission may define.
inline constexpr std::size_t kMaxClusters = 100;

/// Parses a mission definition and validates it as a whole (Mission::validate()). Unknown
/// fields anywhere, wrong types, missing required fields and out-of-range values are errors.
/// Top-level keys listed in `extra_keys` are ignored (known keys are always parsed).
std::variant<Mission, ParamError> mission_from_json(
    const nlohmann::json& j, const std::vector<std::string>& extra_keys = {});
/// The full mission with every default filled in; mission_from_json(mission_to_json(m))
/// gives back m exactly.
nlohmann::json mission_to_json(const Mission& m);

/// A list of clusters in the mission's "clusters" format (at most kMaxClusters), read from
/// `j` found at JSON pointer `at` ("/truth/clusters"), which prefixes every error pointer.
/// Checks the format only: validate the values with PopulationPrior::validate().
std::variant<std::vector<Cluster>, ParamError> clusters_from_json(const nlohmann::json& j,
                                                                  const std::string& at);
/// A "motion" object read from `j` at JSON pointer `at`; its missing fields are `base`'s (a
/// scenario's "truth"/"motion" states only what differs from the mission's motion).
std::variant<MotionParams, ParamError> motion_from_json(const nlohmann::json& j, const std::string& at,
                                                       const MotionParams& base);
/// The "motion" object of mission_to_json.
nlohmann::json motion_to_json(const MotionParams& motion);

/// The "clusters" array of mission_to_json.
nlohmann::json clusters_to_json(const std::vector<Cluster>& clusters);

/// A scan line: {"t": k, "agent": {"x": .., "y": ..}, "detections": [[x, y], ...]}; `t` and
/// `agent` required, `detections` defaults to []. Also runs Scan::validate().
std::variant<Scan, ParamError> scan_from_json(const nlohmann::json& j);
nlohmann::json scan_to_json(const Scan& s);

/// The scans of one tick of mission `m`: {"t", "scans": [{"agent": <name>, "agent_pose":
/// {"x", "y"}, "detections"?: [[x, y], ...]}]} (any subset of the team, each agent at most
/// once, in any order: they are applied in the team's order), or, for a team of one, the one
/// scan line above. An agent the mission does not have is an error at "/scans/<i>/agent".
/// A team's form may add "poses": [{"agent", "agent_pose": {"x", "y"}}] (aircraft that did not
/// scan, where they are: no filter update) and "link_lost": [NAME, ...] (aircraft whose link
/// is lost: silent at this tick's plan); the server adds both from its autopilot links.
std::variant<TeamScan, ParamError> team_scan_from_json(const nlohmann::json& j, const Mission& m);
/// The stored form: a team of one's scan as scan_to_json (what was stored before teams),
/// a team's as {"t", "scans": [...], "poses"?, "link_lost"?} in the team's order.
nlohmann::json team_scan_to_json(const TeamScan& s, const Mission& m);

}  // namespace unisat::api
