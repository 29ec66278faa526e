// Sensor model (science brief section 2): position measurements with Gaussian noise, a
// two-radius detection profile, and Poisson clutter uniform over the sensor disc.
//
//   z = H x + w,  H = [I 0],  w ~ N(0, sigma^2 I)
//   P_D(d) = p_d                                   d <= r_in
//          = p_d (r_out - d) / (r_out - r_in)      r_in < d < r_out
//          = 0                                     d >= r_out
//   kappa(z) = clutter_rate / (pi r_out^2) inside the disc of radius r_out.
#pragma once

#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat {

struct SensorParams {
  double p_d = 0.8825;       ///< detection probability inside r_in
  double r_in = 80.0;        ///< metres: full detection radius
  double r_out = 120.0;      ///< metres: field-of-view radius, P_D = 0 beyond
  double sigma = 5.0;        ///< metres: standard deviation of the position noise
  double clutter_rate = 0.01;  ///< mean number of false detections per scan (> 0)

  Validation validate() const;
};

class SensorModel {
 public:
  explicit SensorModel(const SensorParams& p);

  const SensorParams& params() const { return p_; }

  /// Detection probability of an object at distance d_m from the agent.
  double p_d_at_distance(double d_m) const {
    if (d_m <= p_.r_in) return p_.p_d;
    if (d_m >= p_.r_out) return 0.0;
    return p_.p_d * (p_.r_out - d_m) / (p_.r_out - p_.r_in);
  }
  double p_d(const Vec2& agent, double x, double y) const {
    const double dx = x - agent.x(), dy = y - agent.y();
    return p_d_at_distance(std::sqrt(dx * dx + dy * dy));
  }
  /// log N(z; pos, sigma^2 I).
  double log_likelihood(double zx, double zy, double x, double y) const {
    const double dx = zx - x, dy = zy - y;
    return log_norm_ - 0.5 * (dx * dx + dy * dy) * inv_var_;
  }
  /// Measurement noise covariance R.
  Mat2 R() const { return Mat2::Identity() * (p_.sigma * p_.sigma); }
  /// log kappa(z) for z inside the field of view.
  double log_kappa() const { return log_kappa_; }
  /// True when the point is inside the field of view (distance < r_out).
  bool in_view(const Vec2& agent, const Vec2& z) const { return (z - agent).norm() < p_.r_out; }

 private:
  SensorParams p_;
  double inv_var_;
  double log_norm_;
  double log_kappa_;
};

}  // namespace unisat
