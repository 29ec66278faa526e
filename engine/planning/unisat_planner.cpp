#include "engine/planning/unisat_planner.h"


namespace unisat {

UnisatPlanner::UnisatPlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission),
      params_(params),
      agent_(mission.agent, mission.workspace, mission.motion.dt),
      motion_(mission.motion),
      sensor_(mission.sensor) {}

PlanResult UnisatPlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  const BeliefRollout start = rollout_from(req, mission_, motion_, sensor_);
  PlanResult res = evaluate_trajectories(agent_, params_, req.agent_m, cancel, [&]() -> PointEvaluator {
    return [b = start](PlanCandidate& c, const Vec2& u, int steps) mutable {
      b.predict(steps);
      c.value += b.observe_ideal(u);
    };
  });
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
