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
    return [b = start, posterior = params_.reward == UnisatReward::PosteriorEntropy](PlanCandidate& c, const Vec2& u,
                                                                                      int steps) mutable {
      b.predict(steps);
      const double reduction = b.observe_ideal(u);
      c.value += posterior ? -b.entropy() : reduction;
    };
  });
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
