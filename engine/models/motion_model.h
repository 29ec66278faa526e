// Single-object motion models (science brief section 2).
//
//   random walk:                x+ = x + v,  v ~ N(0, diag(sigma^2, sigma^2, 0, 0)) per step;
//                               the velocity stays zero.
//   near-constant velocity:     x+ = F x + v, F = [I dt I; 0 I],
//                               Q = sigma^2 [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]
//                               (sigma in m/s^(3/2), white-noise acceleration).
#pragma once

#include <span>

#include "engine/core/param_error.h"
#include "engine/core/rng.h"
#include "engine/core/state.h"

namespace unisat {

enum class MotionKind { RandomWalk, NearConstantVelocity };

struct MotionParams {
  MotionKind model = MotionKind::RandomWalk;
  /// Process noise: m per step for the random walk, m/s^(3/2) for near-constant velocity.
  /// 0.1 m per step by default: the paper's objects drift slowly (a person who has stopped,
  /// grazing animals); walking objects are about 1 m per step.
  double sigma = 0.1;
  /// Step length in seconds.
  double dt = 1.0;
  /// Standard deviation (m/s) of the initial velocity of prior particles and births
  /// under near-constant velocity; ignored (velocity is zero) under the random walk.
  double velocity_sigma = 1.0;

  Validation validate() const;
};

class MotionModel {
 public:
  explicit MotionModel(const MotionParams& p);

  const MotionParams& params() const { return p_; }
  const Mat4& F() const { return F_; }
  const Mat4& Q() const { return Q_; }
  bool has_velocity() const { return p_.model == MotionKind::NearConstantVelocity; }

  /// Kalman prediction of a Gaussian by one step.
  Gaussian predict(const Gaussian& g) const;
  /// The n-step transition: x_{k+n} = F_n x_k + v, v ~ N(0, Q_n), Q_n = sum_{i<n} F^i Q F^i'.
  struct Transition {
    Mat4 F, Q;
  };
  Transition transition(int steps) const;
  /// Kalman prediction by a transition (several steps at once).
  static Gaussian predict(const Gaussian& g, const Transition& tr);
  /// Samples one step of motion for every particle (structure-of-arrays, in place).
  void predict_particles(std::span<double> px, std::span<double> py, std::span<double> vx,
                         std::span<double> vy, Rng& rng) const;

 private:
  MotionParams p_;
  Mat4 F_;
  Mat4 Q_;
  Eigen::Matrix2d q_chol_;  // Cholesky factor of the per-axis [pos, vel] noise block
};

}  // namespace unisat
