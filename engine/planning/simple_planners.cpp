#include "engine/planning/simple_planners.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/planning/coverage_path.h"

namespace unisat {

LawnmowerPlanner::LawnmowerPlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission), params_(params), agent_(mission.agent, mission.workspace, mission.motion.dt) {}

PlanResult LawnmowerPlanner::plan(const PlanRequest& req, const std::atomic<bool>* /*cancel*/) {
  const Workspace& ws = mission_.workspace;
  if (!started_) {
    // Lanes parallel to x, 2 r_in apart by default, from the lane nearest the start.
    const double spacing = params_.lane_spacing_m > 0 ? params_.lane_spacing_m : 2.0 * mission_.sensor.r_in;
    waypoints_ = lawnmower_waypoints(ws, req.agent_m, spacing, 8 * lawnmower_lanes(ws, spacing));
    if (waypoints_.empty()) waypoints_.push_back(req.agent_m);
    started_ = true;
  }
  const double step = mission_.agent.speed_mps * mission_.motion.dt;
  while (next_ + 1 < waypoints_.size() && (waypoints_[next_] - req.agent_m).norm() <= 0.5 * step) ++next_;
  const Vec2 d = waypoints_[next_] - req.agent_m;
  PlanResult res;
  for (Action a = 0; a < agent_.num_actions(); ++a) {
    PlanCandidate c;
    c.action = a;
    c.path = agent_.trajectory(req.agent_m, a, params_.horizon);
    // Value: how much one step of the action closes the distance to the waypoint.
    c.value = d.norm() - (waypoints_[next_] - agent_.step(req.agent_m, a)).norm();
    res.candidates.push_back(std::move(c));
  }
  res.best = argmax(res.candidates);
  return res;
}

RandomPlanner::RandomPlanner(const Mission& mission, const PlannerParams& params, std::uint64_t seed)
    : params_(params), agent_(mission.agent, mission.workspace, mission.motion.dt), rng_(seed) {}

PlanResult RandomPlanner::plan(const PlanRequest& req, const std::atomic<bool>* /*cancel*/) {
  PlanResult res;
  for (Action a = 0; a < agent_.num_actions(); ++a) {
    PlanCandidate c;
    c.action = a;
    c.path = agent_.trajectory(req.agent_m, a, params_.horizon);
    res.candidates.push_back(std::move(c));
  }
  res.best = static_cast<Action>(rng_.below(static_cast<std::uint64_t>(agent_.num_actions())));
  res.candidates[static_cast<std::size_t>(res.best)].value = 1.0;
  return res;
}

}  // namespace unisat
