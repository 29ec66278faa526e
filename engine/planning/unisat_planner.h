// The UniSaT planner (Santos, Moon, Scherer and Nguyen, "UniSaT: Unified-Objective Belief
// Model and Planner to Search for and Track Multiple Objects"): for every candidate path, roll
// the agent along it and, every sample interval, predict the LMB belief and apply the PIMS
// (belief_rollout.h). The value is the mutual information gained, summed over the sample
// points,
//
//   V(a) = sum_j [ h(X_j | Z_{1:j-1}) - h(X_j | Z_{1:j}) ],
//
// (the paper's eq. 8; science brief section 5). The paper goes on to write it as
// V(a) = -sum_j h(X_j | Z_j) (eq. 9), "since h(X) does not depend on the action", which holds
// for the first point only: h(X_j) for j > 1 is the prediction of a belief the earlier points
// of this trajectory updated. PlannerParams::reward = PosteriorEntropy plans with that form.
//
// Which paths it scores (candidate_paths.h):
//   Paper   the paper's 13: the agent's straight trajectories over the horizon H ("unisat").
//   Goals   the paper's 13 held at their end point, and a goal-directed path per area with
//           unfound mass (fly there, then hover over it when its mass is tight, within r_in / 2,
//           or orbit it at r_in) and per group of found tracks (fly there and hover), all scored
//           over the same sample points of one common horizon: the steps to the farthest goal
//           plus H, rounded up to a sample interval ("unisat-goals").
//   Tree    sequences of `tree_depth` straight segments of H steps each, the `tree_beam` best
//           prefixes (by their value so far) kept after each segment and extended by every
//           heading; the candidates are the last level's ("unisat-tree").
// The agent flies the chosen path for the replanning interval and plans again.
//
// For a team, the rollout of the planned agent's candidate also holds the other agents'
// chosen paths (PlanRequest::team), observed at every sample point in agent order, and the
// value is the team's information: the agent is rewarded for what the team learns with it,
// not for what another aircraft learns anyway.
//
// The value balances search (SMC labels that could be found, or ruled out by negative
// observations) and track (GM covariances shrunk by a new measurement) with no weight.
#pragma once

#include "engine/planning/candidate_paths.h"
#include "engine/planning/planner.h"

namespace unisat {

enum class UnisatCandidates { Paper, Goals, Tree };

class UnisatPlanner : public Planner {
 public:
  UnisatPlanner(const Mission& mission, const PlannerParams& params, UnisatCandidates candidates);
  std::string name() const override;
  int replan_interval() const override { return params_.replan_interval; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;
  /// The value it plans with: PlannerParams::reward, else its own (the posterior form for the
  /// goal-directed candidates, the information for the paper's and the tree).
  UnisatReward reward() const;

  /// The goal-directed paths of agent `agent` from `start_m` on the request's belief, and the
  /// common horizon they are scored over (the paper's 13 first, held at their end).
  std::vector<PathCandidate> goal_paths(const PlanRequest& req, int& horizon) const;

 private:
  PlanResult plan_tree(const PlanRequest& req, const BeliefRollout& start, const std::atomic<bool>* cancel) const;

  Mission mission_;
  PlannerParams params_;
  UnisatCandidates candidates_;
  std::vector<AgentModel> agents_;
  MotionModel motion_;
  std::vector<SensorModel> sensors_;
};

}  // namespace unisat
