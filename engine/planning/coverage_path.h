// A boustrophedon ("lawnmower") coverage path over the workspace's search area: lanes parallel
// to x, `lane_spacing_m` apart from half a spacing above the area's bottom, each flown across
// the area's span at its y (a concave polygon's gaps included), starting at the lane nearest the
// start point. Used for scripted scenes and the coverage baseline.
#pragma once

#include <vector>

#include "engine/core/state.h"
#include "engine/models/workspace.h"

namespace unisat {

/// A contiguous run of lanes, [first, first + count): the sector one aircraft of a team sweeps.
struct LaneBand {
  int first = 0;
  int count = 0;
};

/// The waypoints after `start`: for each of `lane_visits` lanes (sweeping up and down the area
/// repeatedly), the point of the lane below or above the previous waypoint (moved into the lane's
/// span), then the lane's far end.
std::vector<Vec2> lawnmower_waypoints(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                      int lane_visits);
/// The same within `band` (lanes outside it are never flown): the sweep starts at the band's
/// lane nearest the start and turns at the band's first and last lanes. The whole area's band
/// gives lawnmower_waypoints' path.
std::vector<Vec2> lawnmower_waypoints(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                      int lane_visits, LaneBand band);
/// Number of lanes lawnmower_waypoints uses over the area's height.
int lawnmower_lanes(const Workspace& ws, double lane_spacing_m);
/// Aircraft `agent`'s share of `lanes` lanes in a team of `team` (parallel-track sectors: the
/// lanes split into contiguous bands, south to north in the team's order, sizes differing by
/// at most one). With more aircraft than lanes, the extra ones share a lane (agent mod lanes).
LaneBand team_lane_band(int lanes, int agent, int team);

/// Agent positions, flown at `step_m` per time step for steps 0..steps-1 (position 0 is `start`).
std::vector<Vec2> lawnmower_path(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                 double step_m, int steps);

}  // namespace unisat
