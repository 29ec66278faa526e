// The agent (a UAV that knows its own position) and its discrete action set: "stay" plus
// `headings` straight trajectories at evenly spaced directions (12 by default, 30 degrees
// apart). An action that would leave the workspace is clipped at its border.
//
// Two angle conventions, kept apart by name: heading_rad() is the plane's mathematical angle
// (from east, the +x axis, counter-clockwise), what the motion is computed with; everything
// a client reads (action_name, compass_heading_deg) is a compass heading, as C2 tools read
// "heading": degrees from north (+y), clockwise, in [0, 360). Action k >= 1 flies the angle
// (k - 1) * 360 / headings, i.e. the compass heading 90 - (k - 1) * 360 / headings (mod 360):
// with 12 headings action 1 is "heading 90" (east), action 4 "heading 0" (north).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/state.h"
#include "engine/models/sensor_model.h"
#include "engine/models/workspace.h"

namespace unisat {

struct AgentParams {
  std::string name = "uav1";   ///< the aircraft's name in a team (unique in the mission)
  Vec2 start_m{600.0, 600.0};  ///< start position
  double speed_mps = 10.0;     ///< ground speed
  int headings = 12;           ///< straight trajectories besides "stay"
  /// The aircraft's own sensor; none: the mission's.
  std::optional<SensorParams> sensor;

  Validation validate(const Workspace& ws) const;
};

/// Action 0 is "stay"; action k in 1..headings flies the angle (k - 1) * 360 / headings
/// degrees from east, counter-clockwise (see above for its compass heading).
using Action = int;

class AgentModel {
 public:
  AgentModel(const AgentParams& p, const Workspace& ws, double dt_s);

  int num_actions() const { return p_.headings + 1; }
  /// The direction of an action as the plane's angle in radians, from east, counter-clockwise
  /// (0 for "stay"). Not a compass heading.
  double heading_rad(Action a) const;
  /// The compass heading of action a >= 1: degrees from north, clockwise, in [0, 360).
  double compass_heading_deg(Action a) const;
  /// "stay" or "heading H" with H the compass heading in degrees: "heading 0" flies north,
  /// "heading 90" east.
  std::string action_name(Action a) const;
  /// Position after one step of action a from pos, clipped to the workspace.
  Vec2 step(const Vec2& pos, Action a) const;
  /// Positions after each of `steps` steps of action a.
  std::vector<Vec2> trajectory(const Vec2& pos, Action a, int steps) const;

  const AgentParams& params() const { return p_; }

 private:
  AgentParams p_;
  Workspace ws_;
  double dt_s_;
};

}  // namespace unisat
