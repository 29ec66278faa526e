// Wire format of simulations and Monte Carlo studies.
#pragma once

#include <nlohmann/json.hpp>
#include <variant>

#include "engine/simulation/monte_carlo.h"
#include "engine/simulation/simulation.h"

namespace unisat::api {

/// {"t", "agent": {"x", "y"}, "action", "action_name", "replanned", "candidates": [{"action",
///  "value", "objectives"?, "path"? (only when replanned)}], "detections", "estimates": [...],
///  "cardinality", "entropy", "hypotheses", "truth": [{"id", "x", "y"}], "ospa2"}, the agent's
/// fields the first agent's and "detections" the whole team's; a team of more than one adds
/// "agents": [{"name", "agent", "action", "action_name", "candidates", "detections"}].
nlohmann::json step_json(const StepRecord& r, const std::vector<AgentModel>& agents);
/// {"summary": {"ospa2_final", "ospa2_mean", "found", "truth", "steps"}}
nlohmann::json summary_json(const SimulationSummary& s);

nlohmann::json run_result_json(const RunResult& r);
std::variant<RunResult, ParamError> run_result_from_json(const nlohmann::json& j);
nlohmann::json aggregate_json(const Aggregate& a);

}  // namespace unisat::api
