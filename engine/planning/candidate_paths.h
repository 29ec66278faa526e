// The paths a planner scores. The paper's candidates are the agent's 13 straight trajectories
// over the horizon H (agent_model.h). They see H steps of flight (400 m at 10 m/s for H = 40),
// so an area farther off is worth nothing to any of them. Beyond that reach (ours, not the
// paper's; science brief section 5), two ways to make candidates that are still paths of
// waypoints, scored by the same reward over sample points:
//
//   goal-directed   a candidate per area with remaining probability of containment (the SMC
//                   mass of a prior cluster's labels still expected) and per group of found
//                   tracks: fly straight to the goal at the agent's speed, then hover over it
//                   or orbit it at the sensor's r_in (the orbit's sensor disc sweeps the ring
//                   out to 2 r_in). Every candidate, the 13 straight ones holding their end
//                   point past H, is scored over the same sample points of one common horizon
//                   long enough to reach the farthest goal and dwell there for H steps, so
//                   that values compare like for like.
//   tree            sequences of headings: `depth` segments of H steps each, the best `beam`
//                   prefixes kept after each segment (unisat_planner.cpp).
//
// A candidate's `action` is its index: 0..headings the paper's (0 "stay"), then the goals in
// the order goal_candidates gives them. Its name says what it flies ("stay", "heading 90",
// "north-east: orbit", "found 2: hover").
#pragma once

#include <string>
#include <vector>

#include "engine/belief/estimator.h"
#include "engine/belief/lmb.h"
#include "engine/models/agent_model.h"
#include "engine/models/population_prior.h"
#include "engine/models/sensor_model.h"
#include "engine/models/workspace.h"

namespace unisat {

/// A place worth flying to, and what to do there.
struct Goal {
  enum class Kind { Area, Tracks };
  Kind kind = Kind::Area;
  int index = 0;          ///< the prior cluster (Area) or the group of found tracks (Tracks)
  std::string name;       ///< the cluster's name, or "found <k>"
  Vec2 at_m = Vec2::Zero();  ///< the mass-weighted centre
  double mass = 0.0;      ///< expected objects still unfound there (Area) or found tracks (Tracks)
  /// Spread of what is there about at_m: sqrt(trace Sigma / 2) of the unfound mass (Area), or
  /// the largest distance of a track from at_m (Tracks), metres.
  double spread_m = 0.0;
};

struct GoalParams {
  /// An area is a goal while at least this many of its expected objects are still unfound
  /// (sum over its labels of r times the SMC share).
  double min_area_mass = 0.05;
  /// Found tracks closer than this (metres) to one of a group belong to that group; 0: the
  /// sensor's 2 r_in (one hover sees the group).
  double group_distance_m = 0.0;
  /// At most this many areas (the ones with the most unfound mass) and groups (the largest)
  /// become goals, so that a plan's cost stays bounded whatever the definition.
  int max_areas = 8;
  int max_track_groups = 4;
};

/// The goals on the LMB of the belief: the prior clusters with unfound mass (in cluster order;
/// the max_areas heaviest), then the groups of found tracks of the estimate (GM estimates, by
/// single linkage; the max_track_groups largest), in the order of their first label.
std::vector<Goal> goal_candidates(const Lmb& lmb, const std::vector<Estimate>& estimates,
                                  const PopulationPrior& prior, const SensorParams& sensor,
                                  const GoalParams& params = {});

/// Steps the agent needs to reach `to` from `from` (0 for a standing agent, or one already there).
int steps_to(const AgentModel& agent, double dt_s, const Vec2& from, const Vec2& to);

/// `path` (positions after each step) lengthened to `steps` by holding its last point (the
/// start when it is empty).
std::vector<Vec2> held(std::vector<Vec2> path, const Vec2& start, int steps);

/// Fly straight to `goal` and hover there: the positions after each of `steps` steps.
std::vector<Vec2> hover_path(const Workspace& ws, const Vec2& start, const Vec2& goal, double step_m, int steps);
/// Fly straight to the nearest point of the circle of radius `radius_m` about `goal`, then
/// fly round it counter-clockwise at the same speed (kept inside the workspace).
std::vector<Vec2> orbit_path(const Workspace& ws, const Vec2& start, const Vec2& goal, double radius_m,
                             double step_m, int steps);

}  // namespace unisat
