#include "engine/planning/team_planner.h"

namespace unisat {

const std::vector<Vec2>& chosen_path(const PlanResult& plan) {
  static const std::vector<Vec2> none;
  if (plan.candidates.empty()) return none;
  return plan.candidates[static_cast<std::size_t>(plan.best)].path;
}

TeamPlanResult plan_team(Planner& planner, const PlanRequest& base, const std::vector<Vec2>& positions,
                         int max_rounds, const std::atomic<bool>* cancel, const std::vector<bool>& counted) {
  const int n = static_cast<int>(positions.size());
  const auto is_counted = [&](int k) { return counted.empty() || counted[static_cast<std::size_t>(k)]; };
  TeamPlanResult out;
  out.agents.resize(positions.size());
  // The choices (-1: not planned yet) of the counted agents, and what each agent planned
  // against last; an agent whose view has not changed since would plan the same again
  // (planners are deterministic in their inputs), so it is not asked. A silent agent's choice
  // is in no one's view.
  std::vector<int> choice(positions.size(), -1);
  std::vector<std::vector<int>> seen(positions.size());
  const int rounds = planner.cooperative() && n > 1 ? std::max(1, max_rounds) : 1;
  for (int round = 0; round < rounds; ++round) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      std::vector<int> view = choice;
      view[ui] = -1;
      if (round > 0 && seen[ui] == view) continue;
      PlanRequest req = base;
      req.agent = i;
      req.agent_m = positions[ui];
      req.team.clear();
      req.counted = counted.empty() ? nullptr : &counted;
      for (int k = 0; k < n; ++k)
        if (view[static_cast<std::size_t>(k)] >= 0)
          req.team.push_back(TeamPath{k, &chosen_path(out.agents[static_cast<std::size_t>(k)])});
      seen[ui] = std::move(view);
      PlanResult p = planner.plan(req, cancel);
      if (p.status == PlanStatus::Cancelled) {
        out.status = PlanStatus::Cancelled;
        return out;
      }
      if (is_counted(i)) {
        if (p.best != choice[ui]) changed = true;
        choice[ui] = p.best;
      }
      out.agents[ui] = std::move(p);
    }
    out.rounds = round + 1;
    if (round > 0 && !changed) break;
  }
  return out;
}

}  // namespace unisat
