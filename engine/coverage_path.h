// A boustrophedon ("lawnmower") coverage path over the workspace: lanes parallel to x,
// `lane_spacing_m` apart, starting at the lane nearest the start point, flown at `step_m`
// per time step. Used for scripted scenes and the coverage baseline.
#pragma once

#include <vector>

#include "engine/state.h"
#include "engine/workspace.h"

namespace unisat {

/// Agent positions for steps 0..steps-1 (position 0 is `start`).
std::vector<Vec2> lawnmower_path(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                 double step_m, int steps);

}  // namespace unisat
