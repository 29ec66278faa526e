// The aircraft of a stored tick message (api/wire/tick_json.h), read the same way for a team and for
// a team of one: a team's tick lists them in "agents"; a team of one's tick has its agent at
// the top level, named "uav1" (the name of a team of one, engine/models/agent_model.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/state.h"

namespace unisat::api {

struct TickAircraft {
  std::string name;
  Vec2 pos = Vec2::Zero();                ///< local metres (NaN when the stored value is null)
  std::string action_name;                ///< "stay", "heading 90", ...
  const nlohmann::json* plan = nullptr;   ///< its plan object in the tick, or a null json
};

/// The tick's aircraft in the team's order. `tick` must outlive the result.
std::vector<TickAircraft> tick_aircraft(const nlohmann::json& tick);

/// The compass heading of an action name ("heading 90" -> 90), NaN for "stay" or another text.
double heading_of(const std::string& action_name);

}  // namespace unisat::api
