// The UniSaT planner (Santos, Moon, Scherer and Nguyen, "UniSaT: Unified-Objective Belief
// Model and Planner to Search for and Track Multiple Objects"): for every action a, roll the
// agent along its straight trajectory for the horizon H and, every sample interval, predict
// the LMB belief and apply the PIMS (belief_rollout.h). The value is the mutual
// information gained, summed over the sample points,
//
//   V(a) = sum_j [ h(X_j | Z_{1:j-1}) - h(X_j | Z_{1:j}) ],
//
// (the paper's eq. 8; science brief section 5). The paper goes on to write it as
// V(a) = -sum_j h(X_j | Z_j) (eq. 9), "since h(X) does not depend on the action", which holds
// for the first point only: h(X_j) for j > 1 is the prediction of a belief the earlier points
// of this trajectory updated. PlannerParams::reward = PosteriorEntropy plans with that form.
//
// For a team, the rollout of the planned agent's candidate also holds the other agents'
// chosen trajectories (PlanRequest::team), observed at every sample point in agent order, and
// the value is the team's information: the agent is rewarded for what the team learns with
// it, not for what another aircraft learns anyway.
//
// The value balances search (SMC labels that could be found, or ruled out by negative
// observations) and track (GM covariances shrunk by a new measurement) with no weight.
#pragma once

#include "engine/planning/planner.h"

namespace unisat {

class UnisatPlanner : public Planner {
 public:
  UnisatPlanner(const Mission& mission, const PlannerParams& params);
  std::string name() const override { return "unisat"; }
  int replan_interval() const override { return params_.replan_interval; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;

 private:
  Mission mission_;
  PlannerParams params_;
  std::vector<AgentModel> agents_;
  MotionModel motion_;
  std::vector<SensorModel> sensors_;
};

}  // namespace unisat
