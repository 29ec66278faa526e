// Two sanity planners on the same action set: a lawnmower coverage pattern (the action
// whose heading points closest to the next waypoint of a boustrophedon path, replanned every
// step) and a uniformly random action (seeded).
#pragma once

#include "engine/planning/planner.h"

namespace unisat {

class LawnmowerPlanner : public Planner {
 public:
  LawnmowerPlanner(const Mission& mission, const PlannerParams& params);
  std::string name() const override { return "lawnmower"; }
  int replan_interval() const override { return 1; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;

 private:
  Mission mission_;
  PlannerParams params_;
  AgentModel agent_;
  std::vector<Vec2> waypoints_;
  std::size_t next_ = 0;
  bool started_ = false;
};

class RandomPlanner : public Planner {
 public:
  RandomPlanner(const Mission& mission, const PlannerParams& params, std::uint64_t seed);
  std::string name() const override { return "random"; }
  int replan_interval() const override { return params_.replan_interval; }
  PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) override;

 private:
  PlannerParams params_;
  AgentModel agent_;
  Rng rng_;
};

}  // namespace unisat
