// Simulated sensor: draws the detections of one scan from the true object positions with
// the mission's sensor model (misses by P_D(d), Gaussian noise, Poisson clutter uniform over
// the field-of-view disc). All draws come from the caller's seeded generator.
#pragma once

#include <vector>

#include "engine/models/mission.h"
#include "engine/core/rng.h"
#include "engine/models/sensor_model.h"

namespace unisat {

/// Poisson draw with mean lambda >= 0 (inversion by sequential search; lambda is small here).
int sample_poisson(double lambda, Rng& rng);

/// Which true objects were detected (index into `objects`) and which detections are
/// clutter, for tests and the simulator's bookkeeping.
struct SimulatedScan {
  Scan scan;
  std::vector<int> source;  ///< per detection: the object index, or -1 for clutter
};

SimulatedScan simulate_scan(int t, const Vec2& agent_m, const std::vector<Vec2>& objects_m,
                            const SensorModel& sensor, Rng& rng);

}  // namespace unisat
