#include "engine/models/sensor_model.h"

#include <cmath>
#include <numbers>

namespace unisat {

Validation SensorParams::validate() const {
  if (!is_finite(p_d) || p_d <= 0.0 || p_d > 1.0) return ParamError{"/p_d", "must be in (0, 1]"};
  if (!is_finite(r_in) || r_in < 0.0) return ParamError{"/r_in", "must be a finite number >= 0"};
  if (!is_finite(r_out) || r_out <= 0.0) return ParamError{"/r_out", "must be a finite number > 0"};
  if (r_out < r_in) return ParamError{"/r_out", "must be >= r_in"};
  if (!is_finite(sigma) || sigma <= 0.0) return ParamError{"/sigma", "must be a finite number > 0"};
  if (!is_finite(clutter_rate) || clutter_rate <= 0.0)
    return ParamError{"/clutter_rate",
                      "must be a finite number > 0 (the update divides by the clutter density; "
                      "use a small value such as 1e-6 for an almost clutter-free sensor)"};
  return std::nullopt;
}

SensorModel::SensorModel(const SensorParams& p) : p_(p) {
  const double var = p.sigma * p.sigma;
  inv_var_ = 1.0 / var;
  log_norm_ = -std::log(2.0 * std::numbers::pi * var);
  log_kappa_ = std::log(p.clutter_rate / (std::numbers::pi * p.r_out * p.r_out));
}

}  // namespace unisat
