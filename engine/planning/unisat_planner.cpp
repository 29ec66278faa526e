#include "engine/planning/unisat_planner.h"


namespace unisat {

UnisatPlanner::UnisatPlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission),
      params_(params),
      agents_(agent_models(mission)),
      motion_(mission.motion),
      sensors_(sensor_models(mission)) {}

PlanResult UnisatPlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  const auto self = static_cast<std::size_t>(req.agent);
  const BeliefRollout start = rollout_from(req, mission_, motion_, sensors_[self]);
  PlanResult res = evaluate_trajectories(agents_[self], params_, req.agent_m, cancel, [&]() -> PointEvaluator {
    return [&, b = start, posterior = params_.reward == UnisatReward::PosteriorEntropy](
               PlanCandidate& c, const Vec2& u, int steps, int at) mutable {
      b.predict(steps);
      const double reduction = observe_team(b, req, u, at, sensors_);
      c.value += posterior ? -b.entropy() : reduction;
    };
  });
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
