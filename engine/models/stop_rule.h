// When a mission may stop searching: a rule chosen at creation on the search readout
// (engine/belief/search_areas.h). Either bound, or both (whichever is met first): the
// probability that every object has been found reaches `p_all_found`, or the expected
// number of objects not found falls to `expected_remaining`.
#pragma once

#include <optional>

#include "engine/core/param_error.h"

namespace unisat {

struct StopRule {
  std::optional<double> p_all_found;         ///< stop when P(all found) >= this
  std::optional<double> expected_remaining;  ///< stop when the expected unfound <= this

  bool empty() const { return !p_all_found && !expected_remaining; }
  /// Both bounds in [0, 1]; pointers relative to the rule ("/p_all_found").
  Validation validate() const;
};

}  // namespace unisat
