#include "engine/models/mission.h"

namespace unisat {

Validation Mission::validate() const {
  if (auto e = workspace.validate()) return e->prefixed("/workspace");
  if (prior.clusters.empty()) return ParamError{"/clusters", "must hold at least one cluster"};
  if (auto e = prior.validate()) return e;
  if (auto e = motion.validate()) return e->prefixed("/motion");
  if (!is_finite(survival) || survival <= 0.0 || survival > 1.0)
    return ParamError{"/survival", "must be in (0, 1]"};
  if (!is_finite(prior_survival) || prior_survival <= 0.0 || prior_survival > 1.0)
    return ParamError{"/prior_survival", "must be in (0, 1]"};
  if (auto e = sensor.validate()) return e->prefixed("/sensor");
  if (auto e = birth.validate()) return e->prefixed("/birth");
  if (auto e = agent.validate(workspace)) return e->prefixed("/agent");
  if (auto e = filter.validate()) return e->prefixed("/filter");
  if (duration_steps < 1 || duration_steps > 1000000)
    return ParamError{"/duration", "must be an integer in 1..1000000"};
  if (auto e = stop.validate()) return e->prefixed("/stop");
  return std::nullopt;
}

Validation Scan::validate() const {
  if (t < 0) return ParamError{"/t", "must be >= 0"};
  if (!is_finite(agent_m.x()) || !is_finite(agent_m.y()))
    return ParamError{"/agent", "must hold finite x and y"};
  if (detections_m.size() > 10000) return ParamError{"/detections", "has more than 10000 detections"};
  for (std::size_t j = 0; j < detections_m.size(); ++j)
    if (!is_finite(detections_m[j].x()) || !is_finite(detections_m[j].y()))
      return ParamError{"/detections/" + std::to_string(j), "must be two finite numbers"};
  return std::nullopt;
}

}  // namespace unisat
