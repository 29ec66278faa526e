#include "engine/models/stop_rule.h"

namespace unisat {

Validation StopRule::validate() const {
  if (p_all_found && !(*p_all_found >= 0.0 && *p_all_found <= 1.0))
    return ParamError{"/p_all_found", "must be a probability in [0, 1]"};
  if (expected_remaining && !(*expected_remaining >= 0.0 && *expected_remaining <= 1.0))
    return ParamError{"/expected_remaining", "must be in [0, 1] (expected objects not found)"};
  return std::nullopt;
}

}  // namespace unisat
