#include "engine/planning/multiobjective_planner.h"

#include <algorithm>
#include <cmath>


namespace unisat {

std::vector<double> global_criterion(const std::vector<std::vector<double>>& objectives) {
  const std::size_t n = objectives.size();
  std::vector<double> out(n, 0.0);
  if (n == 0) return out;
  const std::size_t k = objectives.front().size();
  for (std::size_t o = 0; o < k; ++o) {
    double lo = objectives[0][o], hi = objectives[0][o];
    for (const auto& v : objectives) {
      lo = std::min(lo, v[o]);
      hi = std::max(hi, v[o]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double norm = hi > lo ? (objectives[i][o] - lo) / (hi - lo) : 1.0;
      out[i] += (1.0 - norm) * (1.0 - norm);
    }
  }
  for (double& d : out) d = -std::sqrt(d);
  return out;
}

MultiObjectivePlanner::MultiObjectivePlanner(const Mission& mission, const PlannerParams& params, bool informed)
    : mission_(mission),
      params_(params),
      agent_(mission.agent, mission.workspace, mission.motion.dt),
      motion_(mission.motion),
      sensor_(mission.sensor),
      informed_(informed),
      grid_(mission.workspace, mission.prior, params.grid_cell_m,
            informed ? OccupancyGrid::Start::Informed : OccupancyGrid::Start::Uniform) {}

void MultiObjectivePlanner::observe(const Scan& scan) { grid_.observe(scan.agent_m, sensor_); }

PlanResult MultiObjectivePlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  const BeliefRollout start = rollout_from(req, mission_, motion_, sensor_);
  PlanResult res = evaluate_trajectories(agent_, params_, req.agent_m, cancel, [&]() -> PointEvaluator {
    return [this, grid = grid_, b = start, search = 0.0, track = 0.0](PlanCandidate& c, const Vec2& u,
                                                                      int steps) mutable {
      search += grid.discovery(u, sensor_);
      grid.observe(u, sensor_);
      b.predict(steps);
      track += b.observe_ideal(u);
      c.objectives = {search, track};
    };
  });
  std::vector<std::vector<double>> obj;
  for (const auto& c : res.candidates) obj.push_back(c.objectives.empty() ? std::vector<double>{0.0, 0.0} : c.objectives);
  const auto v = global_criterion(obj);
  for (std::size_t k = 0; k < v.size(); ++k) res.candidates[k].value = v[k];
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
