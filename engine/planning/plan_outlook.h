// The planner's view of the search readout: what the chosen plan is predicted to do to
// P(all found), the expected number not found and each area's POA, POD and objects found
// over its horizon. The plan's path is rolled out as the UniSaT planner rolls out every
// candidate (PIMS every sample interval: estimated objects detected at their estimate,
// negative information elsewhere), whichever planner chose it, and both ends are read
// in the LMB form (search_status(const Lmb&, ...)) so that the gain compares like with like.
#pragma once

#include <vector>

#include "engine/belief/search_areas.h"
#include "engine/planning/planner.h"

namespace unisat {

struct PlanOutlook {
  int horizon = 0;     ///< steps looked ahead
  SearchStatus now;    ///< the belief at planning time, LMB form
  SearchStatus end;    ///< predicted at the end of the horizon
};

/// The outlook of flying `path` (the agent's positions after each step, as
/// PlanCandidate::path) from the belief of `req`; `path` shorter than the horizon is
/// rolled out as far as it goes.
PlanOutlook plan_outlook(const PlanRequest& req, const std::vector<Vec2>& path, const Mission& mission,
                         const PlannerParams& params);

}  // namespace unisat
