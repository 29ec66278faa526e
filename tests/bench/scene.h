// A recorded scene for benchmarks and the demo: truth drawn from the mission's prior, the
// agent on a lawnmower path, scans from the simulated sensor. Same seed, same scans.
#pragma once

#include <vector>

#include "engine/coverage_path.h"
#include "engine/ground_truth.h"
#include "engine/mission.h"
#include "engine/sensor_simulator.h"

namespace unisat::bench {

struct RecordedScene {
  std::vector<Scan> scans;
  std::vector<std::vector<TruthObject>> truth;  ///< per step
};

inline RecordedScene record_scene(const Mission& m, int steps, std::uint64_t seed) {
  RecordedScene out;
  Rng rng(seed);
  const MotionModel motion(m.motion);
  const SensorModel sensor(m.sensor);
  auto objects = draw_truth(m.prior, motion, m.workspace, rng);
  const auto path = lawnmower_path(m.workspace, m.agent.start_m, 160.0, m.agent.speed_mps * m.motion.dt, steps);
  for (int t = 0; t < steps; ++t) {
    if (t > 0) move_truth(objects, motion, m.workspace, rng);
    out.truth.push_back(objects);
    out.scans.push_back(simulate_scan(t, path[static_cast<std::size_t>(t)], positions(objects), sensor, rng).scan);
  }
  return out;
}

}  // namespace unisat::bench
