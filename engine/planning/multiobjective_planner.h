// The multi-objective baseline the paper compares against (Nguyen, Vo, Vo, Rezatofighi
// and Ranasinghe 2023, "Multi-objective multi-agent planning for discovering and tracking
// multiple mobile objects", arXiv 2203.04551), on the same sensor and action set:
//
//   search objective  S(a) = sum_j sum_cells o_j(cell) P_D(cell | u_j)   (probability of
//                     discovering an object, the occupancy grid updated by the negative
//                     observation at every sample point along the trajectory);
//   track objective   T(a) = sum_j [h(X_j | Z_{1:j-1}) - h(X_j | Z_{1:j})] over the found
//                     tracks of the baseline's own GLMB tracker (births only, no prior labels);
//
// combined by the global criterion method: each objective is normalised between its worst
// and best value over the candidates, and the action nearest (Euclidean) to the utopia
// point (1, 1) wins. The value reported is minus that distance.
//
// A team is planned as Nguyen et al. plan their agents: each agent's candidates are scored
// with the other agents' chosen trajectories flown alongside (team_planner.h), both objectives
// the team's (the grid seen by every agent at a sample point, in agent order; the tracks'
// information from all of them), and the grid takes every agent's scan.
#pragma once

#include "engine/planning/occupancy_grid.h"
#include "engine/planning/planner.h"

namespace unisat {

class MultiObjectivePlanner : public Planner {
 public:
  /// `informed`: the occupancy grid starts from the prior's intensity ("multiobjective-informed")
  /// instead of the paper's uniform start ("multiobjective"); see occupancy_grid.h.
  MultiObjectivePlanner(const Mission& mission, const PlannerParams& params, bool informed = false);
  std::string name() const override { return informed_ ? "multiobjective-informed" : "multiobjective"; }
  int replan_interval() const override { return params_.replan_interval; }
  void observe(const Scan& scan) override;
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;

  const OccupancyGrid& grid() const { return grid_; }

 private:
  Mission mission_;
  PlannerParams params_;
  std::vector<AgentModel> agents_;
  MotionModel motion_;
  std::vector<SensorModel> sensors_;
  bool informed_;
  OccupancyGrid grid_;
};

/// Global criterion: per candidate, minus the Euclidean distance of its normalised
/// objectives to the utopia point (every objective at its best). An objective that takes
/// the same value for every candidate counts as at its best.
std::vector<double> global_criterion(const std::vector<std::vector<double>>& objectives);

}  // namespace unisat
