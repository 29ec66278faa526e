// The planner's view of the search readout: what the chosen plan is predicted to do to
// P(all found), the expected number not found and each area's POA, POD and objects found
// over its horizon. The plan's path is rolled out as the UniSaT planner rolls out every
// candidate (PIMS every sample interval: estimated objects detected at their estimate,
// negative information elsewhere), whichever planner chose it, and both ends are read
// in the LMB form (search_status(const Lmb&, ...)) so that the gain compares like with like.
#pragma once

#include <atomic>
#include <vector>

#include "engine/belief/search_areas.h"
#include "engine/planning/planner.h"

namespace unisat {

struct PlanOutlook {
  int horizon = 0;     ///< steps looked ahead
  SearchStatus now;    ///< the belief at planning time, LMB form
  SearchStatus end;    ///< predicted at the end of the horizon
};

/// The outlook of the team flying `paths` (per agent, its positions after each step, as
/// PlanCandidate::path; every agent observes at each sample point, in agent order, with its
/// own sensor) from the belief of `req`; paths shorter than the horizon are rolled out as far
/// as the longest goes (a shorter one held at its end), empty ones not at all. `cancel` is
/// read at every sample point, as the planner reads it; once set the outlook throws
/// Cancelled (engine/core/cancel.h).
PlanOutlook plan_outlook(const PlanRequest& req, const std::vector<std::vector<Vec2>>& paths, const Mission& mission,
                         const PlannerParams& params, const std::atomic<bool>* cancel = nullptr);

}  // namespace unisat
