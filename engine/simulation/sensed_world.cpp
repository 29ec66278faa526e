#include "engine/simulation/sensed_world.h"

#include <algorithm>
#include <cassert>

#include "engine/simulation/sensor_simulator.h"

namespace unisat {

SensedWorld::SensedWorld(const SimulationSetup& setup)
    : mission_(resolve_mission(setup, truth_prior_)),
      motion_(setup.scenario.world_motion()),
      world_survival_(setup.scenario.world_survival()),
      sensors_(sensor_models(mission_)),
      truth_rng_(Rng(setup.seed).split(0)) {
  assert(!setup.validate());
  for (std::size_t i = 0; i < mission_.agents.size(); ++i)
    sensor_rngs_.push_back(i == 0 ? Rng(setup.seed).split(1) : Rng(setup.seed).split(1).split(i));
  objects_ = draw_truth(truth_prior_, motion_, mission_.workspace, truth_rng_);
}

std::optional<TeamScan> SensedWorld::sense(int t, const std::vector<std::optional<Vec2>>& poses_m) {
  if (t <= t_ || t >= mission_.duration_steps) return std::nullopt;
  // The truth is drawn at step 0; after it, each step, objects last with the world's survival
  // and move by its motion, as in Simulation::step.
  for (int k = std::max(t_, 0); k < t; ++k) {
    apply_survival(objects_, world_survival_, truth_rng_);
    move_truth(objects_, motion_, mission_.workspace, truth_rng_);
  }
  t_ = t;
  TeamScan out;
  out.t = t;
  const std::vector<Vec2> truth_m = positions(objects_);
  for (std::size_t i = 0; i < sensors_.size() && i < poses_m.size(); ++i) {
    if (!poses_m[i]) continue;
    Scan s = simulate_scan(t, *poses_m[i], truth_m, sensors_[i], sensor_rngs_[i]).scan;
    s.agent = static_cast<int>(i);
    out.scans.push_back(std::move(s));
  }
  return out;
}

}  // namespace unisat
