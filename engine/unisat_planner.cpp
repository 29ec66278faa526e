#include "engine/unisat_planner.h"

#include <set>

#include "engine/belief_rollout.h"

namespace unisat {

UnisatPlanner::UnisatPlanner(const Mission& mission, const PlannerParams& params)
    : mission_(mission),
      params_(params),
      agent_(mission.agent, mission.workspace, mission.motion.dt),
      motion_(mission.motion),
      sensor_(mission.sensor) {}

PlanResult UnisatPlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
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
    BeliefRollout b = start;
    int last = 0;
    for (int j = params_.sample_interval; j <= params_.horizon; j += params_.sample_interval) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        stopped = true;
        return;
      }
      b.predict(j - last);
      last = j;
      c.value += b.observe_ideal(c.path[static_cast<std::size_t>(j - 1)]);
    }
  });
  res.status = stopped ? PlanStatus::Cancelled : PlanStatus::Ok;
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
