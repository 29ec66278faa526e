#include "engine/models/filter_params.h"

namespace unisat {

Validation FilterParams::validate() const {
  if (particles < 1 || particles > 100000) return ParamError{"/particles", "must be an integer in 1..100000"};
  if (max_hypotheses < 1 || max_hypotheses > 100000)
    return ParamError{"/max_hypotheses", "must be an integer in 1..100000"};
  if (!is_finite(prune_threshold) || prune_threshold < 0.0 || prune_threshold >= 1.0)
    return ParamError{"/prune_threshold", "must be in [0, 1)"};
  if (!is_finite(gm_threshold_m) || gm_threshold_m < 0.0)
    return ParamError{"/gm_threshold", "must be a finite number >= 0"};
  if (!is_finite(resample_ess_ratio) || resample_ess_ratio < 0.0 || resample_ess_ratio > 1.0)
    return ParamError{"/resample_ess_ratio", "must be in [0, 1]"};
  if (!is_finite(entropy_cell_m) || entropy_cell_m <= 0.0)
    return ParamError{"/entropy_cell", "must be a finite number > 0"};
  if (!is_finite(gate) || gate <= 0.0 || gate > 1.0) return ParamError{"/gate", "must be in (0, 1]"};
  return std::nullopt;
}

Validation BirthParams::validate() const {
  if (!is_finite(r_b) || r_b < 0.0 || r_b >= 1.0) return ParamError{"/r_b", "must be in [0, 1)"};
  if (!is_finite(lambda_b) || lambda_b < 0.0 || lambda_b > 1000.0)
    return ParamError{"/lambda_b", "must be a number in [0, 1000]"};
  if (!is_finite(sigma_m) || sigma_m < 0.0) return ParamError{"/sigma", "must be a finite number >= 0"};
  if (places_m.size() > kMaxPlaces)
    return ParamError{"/places", "must hold at most " + std::to_string(kMaxPlaces) + " places"};
  for (std::size_t i = 0; i < places_m.size(); ++i)
    if (!is_finite(places_m[i].x()) || !is_finite(places_m[i].y()))
      return ParamError{"/places/" + std::to_string(i), "must be two finite numbers"};
  if ((!places_m.empty() || learn_places) && r_b <= 0.0)
    return ParamError{"/r_b", "must be > 0 when there are birth places (each is a birth of existence r_b)"};
  return std::nullopt;
}

}  // namespace unisat
