#include "engine/multiobjective_planner.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/belief_rollout.h"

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

MultiObjectivePlanner::MultiObjectivePlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission),
      params_(params),
      agent_(mission.agent, mission.workspace, mission.motion.dt),
      motion_(mission.motion),
      sensor_(mission.sensor),
      grid_(mission.workspace, mission.prior, params.grid_cell_m) {}

void MultiObjectivePlanner::observe(const Scan& scan) { grid_.observe(scan.agent_m, sensor_); }

PlanResult MultiObjectivePlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  std::set<Label> estimated;
  for (const auto& e : *req.estimates) estimated.insert(e.label);
  const BeliefRollout start(*req.lmb, estimated, motion_, sensor_, mission_.survival, mission_.prior_survival,
                            mission_.filter.entropy_cell_m);
  PlanResult res;
  res.candidates.resize(static_cast<std::size_t>(agent_.num_actions()));
  std::atomic<bool> stopped{false};
  parallel_for(agent_.num_actions(), params_.threads, [&](int a) {
    PlanCandidate& c = res.candidates[static_cast<std::size_t>(a)];
    c.action = a;
    c.path = agent_.trajectory(req.agent_m, a, params_.horizon);
    OccupancyGrid grid = grid_;
    BeliefRollout b = start;
    double search = 0.0, track = 0.0;
    int last = 0;
    for (int j = params_.sample_interval; j <= params_.horizon; j += params_.sample_interval) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        stopped = true;
        return;
      }
      const Vec2& u = c.path[static_cast<std::size_t>(j - 1)];
      search += grid.discovery(u, sensor_);
      grid.observe(u, sensor_);
      b.predict(j - last);
      last = j;
      track += b.observe_ideal(u);
    }
    c.objectives = {search, track};
  });
  res.status = stopped ? PlanStatus::Cancelled : PlanStatus::Ok;
  std::vector<std::vector<double>> obj;
  for (const auto& c : res.candidates) obj.push_back(c.objectives.empty() ? std::vector<double>{0.0, 0.0} : c.objectives);
  const auto v = global_criterion(obj);
  for (std::size_t k = 0; k < v.size(); ++k) res.candidates[k].value = v[k];
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
