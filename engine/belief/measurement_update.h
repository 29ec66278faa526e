// Single-object measurement updates shared by the filter (real scans) and the planner's
// rollout (ideal scans): which particles of a cloud are under the sensor, the detection
// reweighting of a cloud, and the Kalman update of a Gaussian track.
#pragma once

#include <vector>

#include "engine/belief/particle_cloud.h"
#include "engine/models/sensor_model.h"
#include "engine/core/state.h"

namespace unisat {

/// The particles with P_D > 0 for an agent at agent_m, in index order, with their P_D.
struct ParticlesInView {
  std::vector<int> index;
  std::vector<double> p_d;

  bool empty() const { return index.empty(); }
  std::size_t size() const { return index.size(); }
};

ParticlesInView particles_in_view(const ParticleCloud& c, const Vec2& agent_m, const SensorModel& s);

/// The particles under the sensor reweighted by P_D(x) N(z; x, R) (log-weights
/// log w_i + log_pd[k] + log N, not normalised); only they can explain a detection.
/// log_pd[k] = log P_D of in_view particle k.
ParticleCloud detected_particles(const ParticleCloud& c, const ParticlesInView& in_view,
                                 const std::vector<double>& log_pd, const Vec2& z_m, const SensorModel& s);

/// Kalman update of a Gaussian track with the position measurement z (H = [I 0], R).
Gaussian kalman_update(const Gaussian& g, const Vec2& z_m, const SensorModel& s);

}  // namespace unisat
