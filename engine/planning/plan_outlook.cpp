#include "engine/planning/plan_outlook.h"

namespace unisat {

namespace {

Lmb existence_of(const std::vector<BeliefRollout::Component>& comps) {
  Lmb l;
  l.components.reserve(comps.size());
  for (const auto& c : comps) {
    LmbComponent k;
    k.label = c.label;
    k.r = c.r;
    k.smc_weight = c.smc_weight;
    l.components.push_back(std::move(k));
  }
  return l;
}

}  // namespace

PlanOutlook plan_outlook(const PlanRequest& req, const std::vector<Vec2>& path, const Mission& mission,
                         const PlannerParams& params) {
  const MotionModel motion(mission.motion);
  const SensorModel sensor(mission.sensor);
  BeliefRollout b = rollout_from(req, mission, motion, sensor);
  PlanOutlook o;
  o.now = search_status(*req.lmb, mission.prior);
  const int horizon = std::min(params.horizon, static_cast<int>(path.size()));
  int last = 0;
  for (int j = params.sample_interval; j <= horizon; j += params.sample_interval) {
    b.predict(j - last);
    b.observe_ideal(path[static_cast<std::size_t>(j - 1)]);
    last = j;
  }
  o.horizon = last;
  o.end = search_status(existence_of(b.components()), mission.prior);
  return o;
}

}  // namespace unisat
