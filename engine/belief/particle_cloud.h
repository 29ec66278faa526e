// A weighted particle cloud on the 4-D state, stored as structure of arrays, with
// normalised log-weights (log-sum-exp of log_w is 0).
#pragma once

#include <cstddef>
#include <vector>

#include "engine/core/rng.h"
#include "engine/core/state.h"

namespace unisat {

struct ParticleCloud {
  std::vector<double> px, py, vx, vy;
  std::vector<double> log_w;

  std::size_t size() const { return px.size(); }
  void resize(std::size_t n);
  /// Uniform weights over n particles at the given positions with zero velocity.
  static ParticleCloud from_positions(const std::vector<Vec2>& pos);

  /// Normalises log_w in place and returns the log of the total before normalisation.
  double normalise();
  /// Effective sample size 1 / sum w_i^2.
  double ess() const;
  /// Weighted mean and covariance of the 4-D state (moment matching).
  Gaussian moments() const;
  /// trace of the weighted position covariance (m^2), without the rest of moments().
  double position_spread2() const;
  /// Systematic resampling to n particles with uniform weights.
  void resample(std::size_t n, Rng& rng);
};

}  // namespace unisat
