#include "engine/planning/simple_planners.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/planning/coverage_path.h"

namespace unisat {

LawnmowerPlanner::LawnmowerPlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission), params_(params), agents_(agent_models(mission)), sweeps_(mission.agents.size()) {}

PlanResult LawnmowerPlanner::plan(const PlanRequest& req, const std::atomic<bool>* /*cancel*/) {
  const Workspace& ws = mission_.workspace;
  const AgentModel& agent = agents_[static_cast<std::size_t>(req.agent)];
  Sweep& sw = sweeps_[static_cast<std::size_t>(req.agent)];
  // Lanes parallel to x, 2 r_in apart by default (the aircraft's own sensor), from the lane
  // nearest where it is; a team splits the lanes into one band per counted aircraft, in the
  // team's order.
  const double spacing =
      params_.lane_spacing_m > 0 ? params_.lane_spacing_m : 2.0 * mission_.sensor_of(req.agent).r_in;
  const int lanes = lawnmower_lanes(ws, spacing);
  const bool counted = !req.counted || (*req.counted)[static_cast<std::size_t>(req.agent)];
  int rank = req.agent, team = mission_.team_size();
  if (req.counted) {  // its place among the counted aircraft, and how many they are
    const std::vector<bool>& c = *req.counted;
    rank = static_cast<int>(std::count(c.begin(), c.begin() + req.agent, true));
    team = static_cast<int>(std::count(c.begin(), c.end(), true));
  }
  // A silent aircraft's band is its own of the whole team (it keeps the sweep it has).
  const LaneBand band = counted ? team_lane_band(lanes, rank, std::max(team, 1))
                                : team_lane_band(lanes, req.agent, mission_.team_size());
  if (!sw.started || (counted && (band.first != sw.band.first || band.count != sw.band.count))) {
    sw.waypoints = lawnmower_waypoints(ws, req.agent_m, spacing, 8 * lanes, band);
    if (sw.waypoints.empty()) sw.waypoints.push_back(req.agent_m);
    sw.next = 0;
    sw.band = band;
    sw.started = true;
  }
  const double step = agent.params().speed_mps * mission_.motion.dt;
  while (sw.next + 1 < sw.waypoints.size() && (sw.waypoints[sw.next] - req.agent_m).norm() <= 0.5 * step) ++sw.next;
  const Vec2 d = sw.waypoints[sw.next] - req.agent_m;
  PlanResult res;
  for (Action a = 0; a < agent.num_actions(); ++a) {
    PlanCandidate c;
    c.action = a;
    c.name = agent.action_name(a);
    c.path = agent.trajectory(req.agent_m, a, params_.horizon);
    // Value: how much one step of the action closes the distance to the waypoint.
    c.value = d.norm() - (sw.waypoints[sw.next] - agent.step(req.agent_m, a)).norm();
    res.candidates.push_back(std::move(c));
  }
  res.best = argmax(res.candidates);
  return res;
}

RandomPlanner::RandomPlanner(const Mission& mission, const PlannerParams& params, std::uint64_t seed)
    : params_(params), agents_(agent_models(mission)), rng_(seed) {}

PlanResult RandomPlanner::plan(const PlanRequest& req, const std::atomic<bool>* /*cancel*/) {
  const AgentModel& agent = agents_[static_cast<std::size_t>(req.agent)];
  PlanResult res;
  for (Action a = 0; a < agent.num_actions(); ++a) {
    PlanCandidate c;
    c.action = a;
    c.name = agent.action_name(a);
    c.path = agent.trajectory(req.agent_m, a, params_.horizon);
    res.candidates.push_back(std::move(c));
  }
  res.best = static_cast<Action>(rng_.below(static_cast<std::uint64_t>(agent.num_actions())));
  res.candidates[static_cast<std::size_t>(res.best)].value = 1.0;
  return res;
}

}  // namespace unisat
