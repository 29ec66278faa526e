// Wire format of a simulation scenario (science brief sections 7-8): a mission plus the true
// clusters the ground truth is drawn from, or the settings of the paper's random environment.
//
// Scenario JSON: every mission field in the mission_from_json format (see mission_json.h),
// plus these optional fields:
//   "truth": {"clusters": [...], "motion": {...}, "survival": P_S}
//                                  the world where it differs from what the filter is told, each
//                                  field optional: the true clusters (mission cluster format;
//                                  default the mission's, prior = truth), how the true objects
//                                  move (mission motion format, its missing fields the mission's;
//                                  default the mission's motion) and the probability that a true
//                                  object lasts a step (default the mission's "survival"). The
//                                  world and the model agree unless "motion" or "survival" here
//                                  state a mismatch on purpose (Scenario::mismatched_world).
//   "random_start": bool           default true: the agent starts at a uniform random point
//                                  of the workspace (agent.start is then ignored)
//   "random_clusters": {"min_clusters", "max_clusters", "buffer", "min_sigma", "max_sigma",
//                       "max_correlation", "max_cardinality"}
//                                  every field optional with RandomClusters' defaults (lengths in
//                                  metres). The clusters are then drawn per run (prior = truth),
//                                  so "truth" may not have "clusters" with it. "clusters" may be omitted:
//                                  the mission then gets one placeholder cluster (name
//                                  "placeholder", a Gaussian at the workspace centre with a 64 m
//                                  standard deviation and cardinality [1], i.e. no objects) so
//                                  that Mission::validate passes; a run replaces it.
// The scenario's name is the mission's "name". Unknown fields are errors; error pointers are
// into the scenario JSON as in mission_from_json ("/truth/clusters/2/cardinality/1").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/simulation/scenario.h"

namespace unisat::api {

/// Parses a scenario and validates it as a whole (Scenario::validate()). Top-level keys in
/// `extra_keys` are ignored (the server's mission request adds its own).
std::variant<Scenario, ParamError> scenario_from_json(const nlohmann::json& j,
                                                      const std::vector<std::string>& extra_keys = {});
/// The full scenario with every default filled in ("truth" with its "clusters" always, except with
/// "random_clusters"; its "motion" and "survival" only when the scenario states them);
/// scenario_from_json(scenario_to_json(s)) gives back s when s.name equals s.mission.name (and,
/// with random_clusters, s.truth equals s.mission.prior).
nlohmann::json scenario_to_json(const Scenario& s);

/// The built-in scenario names, in this order: base, bimodal, high-variance, overestimate,
/// underestimate, random (the paper's six cases: objects that drift slowly, 0.1 m a step, and
/// do not leave), then base-walking, ..., random-walking (the same six with objects that walk,
/// 1 m a step); data/scenarios/NAME.json.
const std::vector<std::string>& builtin_scenario_names();
/// The JSON text of a built-in scenario (embedded in the binary at build time from
/// data/scenarios/NAME.json), or nullptr for an unknown name.
const char* builtin_scenario_text(const std::string& name);

/// A built-in name or a file path (a built-in name wins). On error, a message naming the file
/// (or name), the JSON pointer and the reason: "path: /truth/clusters/0/cardinality: reason".
std::variant<Scenario, std::string> load_scenario(const std::string& name_or_path);

}  // namespace unisat::api
