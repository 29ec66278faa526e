// A boustrophedon ("lawnmower") coverage path over the workspace's search area: lanes parallel
// to x, `lane_spacing_m` apart from half a spacing above the area's bottom, each flown across
// the area's span at its y (a concave polygon's gaps included), starting at the lane nearest the
// start point. Used for scripted scenes and the coverage baseline.
#pragma once

#include <vector>

#include "engine/core/state.h"
#include "engine/models/workspace.h"

namespace unisat {

/// The waypoints after `start`: for each of `lane_visits` lanes (sweeping up and down the area
/// repeatedly), the point of the lane below or above the previous waypoint (moved into the lane's
/// span), then the lane's far end.
std::vector<Vec2> lawnmower_waypoints(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                      int lane_visits);
/// Number of lanes lawnmower_waypoints uses over the area's height.
int lawnmower_lanes(const Workspace& ws, double lane_spacing_m);

/// Agent positions, flown at `step_m` per time step for steps 0..steps-1 (position 0 is `start`).
std::vector<Vec2> lawnmower_path(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                 double step_m, int steps);

}  // namespace unisat
