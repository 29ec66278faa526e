#include "engine/planning/plan_outlook.h"

#include "engine/core/cancel.h"

namespace unisat {

namespace {

/// The rolled-out labels' existence and kind, as the search readout counts them: a label the
/// PIMS detected is found (the rollout keeps its SMC part as a cloud concentrated about the
/// detection, which the filter converts to a GM track), the rest keep their SMC share.
Lmb existence_of(const std::vector<BeliefRollout::Component>& comps) {
  Lmb l;
  l.components.reserve(comps.size());
  for (const auto& c : comps) {
    LmbComponent k;
    k.label = c.label;
    k.r = c.r;
    k.smc_weight = c.detected ? 0.0 : c.smc_weight;
    l.components.push_back(std::move(k));
  }
  return l;
}

}  // namespace

PlanOutlook plan_outlook(const PlanRequest& req, const std::vector<std::vector<Vec2>>& paths, const Mission& mission,
                         const PlannerParams& params, const std::atomic<bool>* cancel) {
  const MotionModel motion(mission.motion);
  const std::vector<SensorModel> sensors = sensor_models(mission);
  BeliefRollout b = rollout_from(req, mission, motion, sensors.front());
  PlanOutlook o;
  o.now = search_status(*req.lmb, mission.prior);
  std::size_t longest = 0;
  for (const auto& p : paths) longest = std::max(longest, p.size());
  const int horizon = std::min(params.horizon, static_cast<int>(longest));
  int last = 0;
  for (int j = params.sample_interval; j <= horizon; j += params.sample_interval) {
    if (is_cancelled(cancel)) throw Cancelled();
    b.predict(j - last);
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (paths[i].empty()) continue;
      const TeamPath tp{static_cast<int>(i), &paths[i]};
      b.observe_ideal(team_position(tp, j), sensors[i]);
    }
    last = j;
  }
  o.horizon = last;
  o.end = search_status(existence_of(b.components()), mission.prior);
  return o;
}

}  // namespace unisat
