// A team's plan on one belief: sequential greedy planning over the agents (the joint
// planning of issue 23). Round 1 plans agent 0 alone, then agent 1 with agent 0's chosen
// trajectory flown alongside in its rollout, and so on; every later round plans each agent
// again with all the others' current choices (an agent none of whose others changed since it
// last planned is not asked again: it would choose the same), until a round changes no agent's
// choice or PlannerParams::team_rounds rounds were done. Each agent's candidates are scored by the
// planner's own criterion on the team's rollout (PlanRequest::team), so the information the
// team gathers is counted once, whoever gathers it, and planning costs at most
// rounds x agents x candidates rollouts (each with every agent's observations), not
// candidates^agents.
//
// For a cooperative planner (UniSaT, the baselines) each change of choice raises the team's
// value of the current joint choice, so the rounds end; a planner that ignores the team (the
// lawnmower, random) plans each agent once. A team of one is one call to the planner, as
// before teams existed.
//
// A silent agent (`counted` false: the mission engine's aircraft that sent no scan for a whole
// replanning interval) is planned too, against the others' choices, so that it has the plan it
// would fly were it back; but no other agent's rollout flies its trajectory, so the team does
// not count on ground it may never see.
#pragma once

#include <atomic>
#include <vector>

#include "engine/planning/planner.h"

namespace unisat {

struct TeamPlanResult {
  PlanStatus status = PlanStatus::Ok;
  std::vector<PlanResult> agents;  ///< per agent, the last round's plan
  int rounds = 0;                  ///< rounds done
};

/// Plans every agent of the team from `positions` (one per agent) on the belief of `base`
/// (its t, lmb and estimates; its agent, agent_m and team are set here). `counted`: per agent,
/// whether the others' rollouts fly its trajectory (empty: every agent's).
TeamPlanResult plan_team(Planner& planner, const PlanRequest& base, const std::vector<Vec2>& positions,
                         int max_rounds, const std::atomic<bool>* cancel, const std::vector<bool>& counted = {});

/// The chosen trajectory of a plan (empty when it has no candidates).
const std::vector<Vec2>& chosen_path(const PlanResult& plan);

}  // namespace unisat
