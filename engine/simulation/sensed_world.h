// The world of a simulated mission, sensed from wherever the aircraft really are: the ground
// truth and each aircraft's simulated sensor with the same seeded streams as Simulation
// (stream 0 the truth, stream 1 the first aircraft's sensor, its split(i) aircraft i's), but
// the aircraft's positions are given at each step instead of flown by the planner. This is
// the detector of a live mission flown by a real or simulated autopilot (`unisat sense`, the
// bridge's end-to-end tests): the same seed gives the same objects as a simulated mission of
// that seed, whoever flies.
#pragma once

#include <optional>
#include <vector>

#include "engine/simulation/ground_truth.h"
#include "engine/simulation/simulation.h"

namespace unisat {

class SensedWorld {
 public:
  /// The setup must be valid (its planner is not used).
  explicit SensedWorld(const SimulationSetup& setup);

  const Mission& mission() const { return mission_; }
  /// The truth after the last sense() (drawn, before any).
  const std::vector<TruthObject>& truth() const { return objects_; }
  /// Time step of the last sense(), -1 before the first.
  int t() const { return t_; }

  /// The scans at step t (> t(), < the duration) of the aircraft at `poses_m` (by agent
  /// index; nullopt: that aircraft does not scan). The truth lives (the world's survival) and
  /// moves t - t() steps first (none before step 0). Nullopt when t is not after t() or not below the duration.
  std::optional<TeamScan> sense(int t, const std::vector<std::optional<Vec2>>& poses_m);

 private:
  PopulationPrior truth_prior_;
  Mission mission_;
  MotionModel motion_;     // the world's (Scenario::world_motion), as Simulation's
  double world_survival_;  // the world's P_S per step (Scenario::world_survival)
  std::vector<SensorModel> sensors_;
  Rng truth_rng_;
  std::vector<Rng> sensor_rngs_;
  std::vector<TruthObject> objects_;
  int t_ = -1;
};

}  // namespace unisat
