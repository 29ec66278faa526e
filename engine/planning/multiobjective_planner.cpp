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
      agents_(agent_models(mission)),
      motion_(mission.motion),
      sensors_(sensor_models(mission)),
      informed_(informed),
      grid_(mission.workspace, mission.prior, params.grid_cell_m,
            informed ? OccupancyGrid::Start::Informed : OccupancyGrid::Start::Uniform) {}

void MultiObjectivePlanner::observe(const Scan& scan) {
  grid_.observe(scan.agent_m, sensors_[static_cast<std::size_t>(scan.agent)]);
}

PlanResult MultiObjectivePlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  const auto self = static_cast<std::size_t>(req.agent);
  const BeliefRollout start = rollout_from(req, mission_, motion_, sensors_[self]);
  PlanResult res = evaluate_trajectories(agents_[self], params_, req.agent_m, cancel, [&]() -> PointEvaluator {
    return [&, grid = grid_, b = start, search = 0.0, track = 0.0](PlanCandidate& c, const Vec2& u, int steps,
                                                                   int at) mutable {
      // The grid seen by the team at this point, in agent order (the planned one at u).
      const auto look = [&](int agent, const Vec2& p) {
        const SensorModel& s = sensors_[static_cast<std::size_t>(agent)];
        search += grid.discovery(p, s);
        grid.observe(p, s);
      };
      bool own_done = false;
      for (const TeamPath& tp : req.team) {
        if (tp.path->empty()) continue;
        if (!own_done && tp.agent > req.agent) {
          look(req.agent, u);
          own_done = true;
        }
        look(tp.agent, team_position(tp, at));
      }
      if (!own_done) look(req.agent, u);
      b.predict(steps);
      track += observe_team(b, req, u, at, sensors_);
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
