// A mission definition as the engine sees it: every model parameter in one struct. The
// api layer maps the mission JSON onto it; validate() checks values and names the field
// with a JSON pointer into that JSON ("/sensor/p_d").
#pragma once

#include <string>
#include <vector>

#include "engine/models/agent_model.h"
#include "engine/models/filter_params.h"
#include "engine/models/motion_model.h"
#include "engine/core/param_error.h"
#include "engine/models/population_prior.h"
#include "engine/models/sensor_model.h"
#include "engine/models/stop_rule.h"
#include "engine/models/workspace.h"

namespace unisat {

struct Mission {
  std::string name = "mission";
  Workspace workspace;
  PopulationPrior prior;
  MotionParams motion;
  double survival = 0.99;  ///< P_S per step of found objects (GM tracks and births)
  /// P_S per step of objects expected but not yet found (SMC tracks of the prior). 1 by
  /// default: the prior's cardinality holds for the whole mission, and an expected object
  /// that is never found fades through negative observations (science brief section 3),
  /// not through the passing of time.
  double prior_survival = 1.0;
  SensorParams sensor;
  BirthParams birth;
  AgentParams agent;
  FilterParams filter;
  int duration_steps = 500;  ///< T
  StopRule stop;             ///< none by default: the mission runs to T

  Validation validate() const;
};

/// One scan: the agent position at time step t and the detections (positions, metres).
struct Scan {
  int t = 0;
  Vec2 agent_m = Vec2::Zero();
  std::vector<Vec2> detections_m;

  Validation validate() const;
};

}  // namespace unisat
