// The agent (a UAV that knows its own position) and its discrete action set: "stay" plus
// `headings` straight trajectories at evenly spaced headings (12 by default, 30 degrees
// apart, heading 0 = east, counter-clockwise). An action that would leave the workspace is
// clipped at its border.
#pragma once

#include <string>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/state.h"
#include "engine/models/workspace.h"

namespace unisat {

struct AgentParams {
  Vec2 start_m{600.0, 600.0};  ///< start position
  double speed_mps = 10.0;     ///< ground speed
  int headings = 12;           ///< straight trajectories besides "stay"

  Validation validate(const Workspace& ws) const;
};

/// Action 0 is "stay"; action k in 1..headings flies heading (k - 1) * 360 / headings degrees.
using Action = int;

class AgentModel {
 public:
  AgentModel(const AgentParams& p, const Workspace& ws, double dt_s);

  int num_actions() const { return p_.headings + 1; }
  /// Heading of an action in radians (0 for "stay").
  double heading_rad(Action a) const;
  /// "stay" or the heading in degrees, e.g. "heading 30".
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
