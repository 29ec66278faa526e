#include "engine/planning/planner.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <map>
#include <thread>

#include "engine/planning/multiobjective_planner.h"
#include "engine/planning/simple_planners.h"
#include "engine/planning/unisat_planner.h"

namespace unisat {

Validation PlannerParams::validate() const {
  if (horizon < 1 || horizon > 10000) return ParamError{"/horizon", "must be an integer in 1..10000"};
  if (sample_interval < 1 || sample_interval > horizon)
    return ParamError{"/sample_interval", "must be an integer in 1..horizon"};
  if (replan_interval < 1 || replan_interval > 10000)
    return ParamError{"/replan_interval", "must be an integer in 1..10000"};
  if (threads < 0 || threads > 256) return ParamError{"/threads", "must be an integer in 0..256"};
  if (team_rounds < 1 || team_rounds > 20) return ParamError{"/team_rounds", "must be an integer in 1..20"};
  if (tree_depth < 1 || tree_depth > 6) return ParamError{"/tree_depth", "must be an integer in 1..6"};
  if (tree_beam < 1 || tree_beam > 13) return ParamError{"/tree_beam", "must be an integer in 1..13"};
  if (!is_finite(grid_cell_m) || grid_cell_m < 1.0) return ParamError{"/grid_cell", "must be a number >= 1"};
  if (!is_finite(lane_spacing_m) || lane_spacing_m < 0.0)
    return ParamError{"/lane_spacing", "must be a number >= 0"};
  return std::nullopt;
}

Validation PlannerParams::validate_for(const std::string& planner, const Mission& m) const {
  if (planner == "multiobjective" || planner == "multiobjective-informed") {
    const double cells = std::ceil(m.workspace.width_m / grid_cell_m) * std::ceil(m.workspace.height_m / grid_cell_m);
    if (!(cells <= kMaxGridCells))
      return ParamError{"/grid_cell", "gives " + std::to_string(static_cast<long long>(std::min(cells, 9e18))) +
                                          " occupancy cells over the workspace; at most 4000000 (a larger cell)"};
  }
  if (planner != "lawnmower") return std::nullopt;
  for (int i = 0; i < m.team_size(); ++i) {
    const double spacing = lane_spacing_m > 0 ? lane_spacing_m : 2.0 * m.sensor_of(i).r_in;
    if (!(spacing > 0))
      return ParamError{"/lane_spacing", "must be > 0 when the sensor's r_in is 0 (the default is 2 r_in)"};
    if (!(std::ceil(m.workspace.height_m / spacing) <= kMaxLanes))
      return ParamError{"/lane_spacing", "gives more than 100000 lawnmower lanes over the workspace's height"};
  }
  return std::nullopt;
}

std::unique_ptr<Planner> make_planner(const std::string& name, const Mission& mission,
                                      const PlannerParams& params, std::uint64_t seed) {
  if (name == "unisat") return std::make_unique<UnisatPlanner>(mission, params, UnisatCandidates::Goals);
  if (name == "unisat-paper") return std::make_unique<UnisatPlanner>(mission, params, UnisatCandidates::Paper);
  if (name == "unisat-tree") return std::make_unique<UnisatPlanner>(mission, params, UnisatCandidates::Tree);
  if (name == "multiobjective") return std::make_unique<MultiObjectivePlanner>(mission, params);
  if (name == "multiobjective-informed") return std::make_unique<MultiObjectivePlanner>(mission, params, true);
  if (name == "lawnmower") return std::make_unique<LawnmowerPlanner>(mission, params);
  if (name == "random") return std::make_unique<RandomPlanner>(mission, params, seed);
  return nullptr;
}

void parallel_for(int n, int threads, const std::function<void(int)>& evaluate) {
  int workers = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::min(workers, n);
  if (workers <= 1) {
    for (int k = 0; k < n; ++k) evaluate(k);
    return;
  }
  std::atomic<int> next{0};
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(workers));
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (int k = next++; k < n; k = next++) evaluate(k);
    });
}

std::vector<PathCandidate> straight_paths(const AgentModel& agent, const Vec2& start_m, int steps) {
  std::vector<PathCandidate> out(static_cast<std::size_t>(agent.num_actions()));
  for (int a = 0; a < agent.num_actions(); ++a)
    out[static_cast<std::size_t>(a)] = PathCandidate{a, agent.action_name(a), agent.trajectory(start_m, a, steps)};
  return out;
}

PlanResult evaluate_paths(std::vector<PathCandidate> paths, int horizon, const PlannerParams& params,
                          const std::atomic<bool>* cancel, const std::function<PointEvaluator()>& make_evaluator) {
  PlanResult res;
  res.candidates.resize(paths.size());
  std::atomic<bool> stopped{false};
  parallel_for(static_cast<int>(paths.size()), params.threads, [&](int k) {
    PathCandidate& from = paths[static_cast<std::size_t>(k)];
    PlanCandidate& c = res.candidates[static_cast<std::size_t>(k)];
    c.action = from.action;
    c.name = std::move(from.name);
    c.path = std::move(from.path);
    c.straight = from.straight;
    PointEvaluator eval = make_evaluator();
    int last = 0;
    for (int j = params.sample_interval; j <= horizon; j += params.sample_interval) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        stopped = true;
        return;
      }
      eval(c, c.path[static_cast<std::size_t>(j - 1)], j - last, j);
      last = j;
    }
  });
  res.status = stopped ? PlanStatus::Cancelled : PlanStatus::Ok;
  return res;
}

PlanResult evaluate_trajectories(const AgentModel& agent, const PlannerParams& params, const Vec2& start_m,
                                 const std::atomic<bool>* cancel, const std::function<PointEvaluator()>& make_evaluator) {
  return evaluate_paths(straight_paths(agent, start_m, params.horizon), params.horizon, params, cancel,
                        make_evaluator);
}

std::vector<AgentModel> agent_models(const Mission& mission) {
  std::vector<AgentModel> out;
  for (const auto& a : mission.agents) out.emplace_back(a, mission.workspace, mission.motion.dt);
  return out;
}

std::vector<SensorModel> sensor_models(const Mission& mission) {
  std::vector<SensorModel> out;
  for (int i = 0; i < mission.team_size(); ++i) out.emplace_back(mission.sensor_of(i));
  return out;
}

double observe_team(BeliefRollout& b, const PlanRequest& req, const Vec2& own_m, int at,
                    const std::vector<SensorModel>& sensors) {
  double reduction = 0.0;
  bool own_done = false;
  for (const TeamPath& p : req.team) {
    if (p.path->empty()) continue;
    if (!own_done && p.agent > req.agent) {
      reduction += b.observe_ideal(own_m, sensors[static_cast<std::size_t>(req.agent)]);
      own_done = true;
    }
    reduction += b.observe_ideal(team_position(p, at), sensors[static_cast<std::size_t>(p.agent)]);
  }
  if (!own_done) reduction += b.observe_ideal(own_m, sensors[static_cast<std::size_t>(req.agent)]);
  return reduction;
}

BeliefRollout rollout_from(const PlanRequest& req, const Mission& mission, const MotionModel& motion,
                           const SensorModel& sensor) {
  std::map<Label, Gaussian> estimated;
  for (const auto& e : *req.estimates) estimated.emplace(e.label, e.moments);
  return BeliefRollout(*req.lmb, estimated, motion, sensor, mission.survival, mission.prior_survival,
                       EntropyParams::of(mission.filter));
}

std::string action_name(const PlanResult& plan, Action a, const AgentModel& agent) {
  for (const auto& c : plan.candidates)
    if (c.action == a) {
      if (!c.name.empty()) return c.name;
      break;
    }
  return a >= 0 && a < agent.num_actions() ? agent.action_name(a) : "path " + std::to_string(a);
}

int argmax(const std::vector<PlanCandidate>& c) {
  int best = 0;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (c[k].value > c[static_cast<std::size_t>(best)].value) best = static_cast<int>(k);
  return best;
}

}  // namespace unisat
