#include "api/wire/simulation_json.h"

#include "api/wire/belief_json.h"

namespace unisat::api {

namespace {

nlohmann::json candidates_json(const StepRecord& r, const PlanResult& plan) {
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : plan.candidates) {
    nlohmann::json cj{{"action", c.action}, {"value", c.value}};
    if (!c.name.empty()) cj["action_name"] = c.name;
    if (!c.objectives.empty()) cj["objectives"] = c.objectives;
    if (r.replanned) {
      nlohmann::json path = nlohmann::json::array();
      for (const auto& p : c.path) path.push_back({p.x(), p.y()});
      cj["path"] = std::move(path);
    }
    cands.push_back(std::move(cj));
  }
  return cands;
}

nlohmann::json detections_json(const Scan& s) {
  nlohmann::json det = nlohmann::json::array();
  for (const auto& z : s.detections_m) det.push_back({z.x(), z.y()});
  return det;
}

}  // namespace

nlohmann::json step_json(const StepRecord& r, const std::vector<AgentModel>& agents) {
  nlohmann::json est = nlohmann::json::array();
  for (const auto& e : r.estimates) est.push_back(estimate_json(e));
  nlohmann::json truth = nlohmann::json::array();
  for (const auto& o : r.truth) truth.push_back({{"id", o.id}, {"x", o.pos().x()}, {"y", o.pos().y()}});
  nlohmann::json det = nlohmann::json::array();
  for (const auto& s : r.scans.scans)
    for (const auto& z : s.detections_m) det.push_back({z.x(), z.y()});
  const AgentStep& lead = r.agents.front();
  nlohmann::json j{{"t", r.t},
                   {"agent", {{"x", lead.agent_m.x()}, {"y", lead.agent_m.y()}}},
                   {"action", lead.action},
                   {"action_name", action_name(lead.plan, lead.action, agents.front())},
                   {"replanned", r.replanned},
                   {"candidates", candidates_json(r, lead.plan)},
                   {"detections", std::move(det)},
                   {"estimates", std::move(est)},
                   {"cardinality", r.cardinality},
                   {"entropy", r.entropy},
                   {"hypotheses", r.hypotheses},
                   {"truth", std::move(truth)},
                   {"ospa2", r.ospa2}};
  if (r.agents.size() > 1) {
    nlohmann::json team = nlohmann::json::array();
    for (std::size_t i = 0; i < r.agents.size(); ++i) {
      const AgentStep& a = r.agents[i];
      team.push_back({{"name", agents[i].params().name},
                      {"agent", {{"x", a.agent_m.x()}, {"y", a.agent_m.y()}}},
                      {"action", a.action},
                      {"action_name", action_name(a.plan, a.action, agents[i])},
                      {"candidates", candidates_json(r, a.plan)},
                      {"detections", detections_json(r.scans.scans[i])}});
    }
    j["agents"] = std::move(team);
  }
  return j;
}

nlohmann::json summary_json(const SimulationSummary& s) {
  nlohmann::json j{{"ospa2_final", s.ospa2_final},
                   {"ospa2_mean", s.ospa2_mean},
                   {"found", s.found},
                   {"truth", s.truth},
                   {"truth_died", s.truth_died},
                   {"steps", s.steps},
                   {"p_all_found_final", s.p_all_found_final}};
  if (!s.stop.empty()) j["stop"] = s.stop;  // the stop rule ended the run before T
  return {{"summary", std::move(j)}};
}

nlohmann::json run_result_json(const RunResult& r) {
  return {{"scenario", r.scenario},
          {"planner", r.planner},
          {"run", r.run},
          {"seed", r.seed},
          {"ospa2_final", r.ospa2_final},
          {"ospa2_mean", r.ospa2_mean},
          {"ospa2_all_final", r.ospa2_all_final},
          {"ospa2_found_final", r.ospa2_found_final},
          {"found", r.found},
          {"truth", r.truth},
          {"plans", r.plans},
          {"stay_fraction", r.stay_fraction},
          {"t_all_found_90", r.t_all_found_90},
          {"t_all_found_95", r.t_all_found_95},
          {"p_all_found_final", r.p_all_found_final},
          {"seconds", r.seconds},
          {"ospa2_curve", r.ospa2_curve}};
}

std::variant<RunResult, ParamError> run_result_from_json(const nlohmann::json& j) {
  try {
    RunResult r;
    r.scenario = j.at("scenario").get<std::string>();
    r.planner = j.at("planner").get<std::string>();
    r.run = j.at("run").get<int>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.ospa2_final = j.at("ospa2_final").get<double>();
    r.ospa2_mean = j.at("ospa2_mean").get<double>();
    r.ospa2_all_final = j.at("ospa2_all_final").get<double>();
    r.ospa2_found_final = j.at("ospa2_found_final").get<double>();
    r.plans = j.at("plans").get<int>();
    r.stay_fraction = j.at("stay_fraction").get<double>();
    // Shards written before the search readout existed never reached it.
    r.t_all_found_90 = j.value("t_all_found_90", -1);
    r.t_all_found_95 = j.value("t_all_found_95", -1);
    // Required: a shard from before it existed would pull the merged mean towards 0.
    r.p_all_found_final = j.at("p_all_found_final").get<double>();
    r.found = j.at("found").get<int>();
    r.truth = j.at("truth").get<int>();
    r.seconds = j.at("seconds").get<double>();
    r.ospa2_curve = j.at("ospa2_curve").get<std::vector<double>>();
    return r;
  } catch (const nlohmann::json::exception& e) {
    return ParamError{"", std::string("not a run result: ") + e.what()};
  }
}

nlohmann::json aggregate_json(const Aggregate& a) {
  return {{"scenario", a.scenario},
          {"planner", a.planner},
          {"runs", a.runs},
          {"ospa2_final_mean", a.ospa2_final_mean},
          {"ospa2_final_ci95", a.ospa2_final_ci95},
          {"ospa2_all_final_mean", a.ospa2_all_final_mean},
          {"ospa2_all_final_ci95", a.ospa2_all_final_ci95},
          {"ospa2_found_final_mean", a.ospa2_found_final_mean},
          {"ospa2_found_final_ci95", a.ospa2_found_final_ci95},
          {"found_mean", a.found_mean},
          {"truth_mean", a.truth_mean},
          {"stay_fraction_mean", a.stay_fraction_mean},
          {"t_all_found_90_mean", a.reached_90 > 0 ? nlohmann::json(a.t_all_found_90_mean) : nlohmann::json()},
          {"reached_all_found_90", a.reached_90},
          {"t_all_found_95_mean", a.reached_95 > 0 ? nlohmann::json(a.t_all_found_95_mean) : nlohmann::json()},
          {"reached_all_found_95", a.reached_95},
          {"t_all_found_95_censored_mean", a.t_all_found_95_censored_mean},
          {"t_all_found_95_censored_ci95", a.t_all_found_95_censored_ci95},
          {"p_all_found_final_mean", a.p_all_found_final_mean},
          {"p_all_found_final_ci95", a.p_all_found_final_ci95},
          {"ospa2_curve_mean", a.ospa2_curve_mean},
          {"ospa2_curve_ci95", a.ospa2_curve_ci95}};
}

}  // namespace unisat::api
