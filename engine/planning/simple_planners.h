// Two sanity planners on the same action set: a lawnmower coverage pattern (the action
// whose heading points closest to the next waypoint of a boustrophedon path, replanned every
// step) and a uniformly random action (seeded). Neither looks at the other agents' plans: a
// team's lawnmower splits the lanes into one band per aircraft (parallel-track sectors, south
// to north in the team's order; team_lane_band) and each aircraft sweeps its own band from its
// own start; when the aircraft the team counts on change (one falls silent or is back:
// PlanRequest::counted), the lanes are split again over those and each of them sweeps its new
// band from where it is (a silent aircraft keeps the sweep it had). Random aircraft wander each
// on their own.
#pragma once

#include "engine/planning/coverage_path.h"
#include "engine/planning/planner.h"

namespace unisat {

class LawnmowerPlanner : public Planner {
 public:
  LawnmowerPlanner(const Mission& mission, const PlannerParams& params);
  std::string name() const override { return "lawnmower"; }
  int replan_interval() const override { return 1; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;
  bool cooperative() const override { return false; }

 private:
  struct Sweep {
    std::vector<Vec2> waypoints;
    std::size_t next = 0;
    bool started = false;
    LaneBand band;  ///< the band it sweeps
  };
  Mission mission_;
  PlannerParams params_;
  std::vector<AgentModel> agents_;
  std::vector<Sweep> sweeps_;  ///< per agent
};

class RandomPlanner : public Planner {
 public:
  RandomPlanner(const Mission& mission, const PlannerParams& params, std::uint64_t seed);
  std::string name() const override { return "random"; }
  int replan_interval() const override { return params_.replan_interval; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;
  bool cooperative() const override { return false; }

 private:
  PlannerParams params_;
  std::vector<AgentModel> agents_;
  Rng rng_;
};

}  // namespace unisat
