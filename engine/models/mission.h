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
  /// P_S per step of found objects (GM tracks and births). 1 by default: the paper's objects do
  /// not leave (science brief section 2), so a found object out of view keeps its existence
  /// and only its position spreads; a false track dies by negative observations, where the
  /// sensor looks and sees nothing. In a simulation it is also the world's: each true object
  /// lasts a step with this probability (Scenario::world_survival).
  double survival = 1.0;
  /// P_S per step of objects expected but not yet found (SMC tracks of the prior): the same
  /// as `survival` unless a definition sets it apart (the mission JSON's default is
  /// "survival"). An expected object that is never found fades through negative observations
  /// (science brief section 3).
  double prior_survival = 1.0;
  SensorParams sensor;
  BirthParams birth;
  /// The team: one aircraft or several sharing the one belief (at least one, names unique).
  std::vector<AgentParams> agents{AgentParams{}};
  FilterParams filter;
  int duration_steps = 500;  ///< T
  StopRule stop;             ///< none by default: the mission runs to T

  Validation validate() const;

  int team_size() const { return static_cast<int>(agents.size()); }
  /// The sensor of agent i: its own, or the mission's.
  const SensorParams& sensor_of(int i) const {
    const auto& a = agents[static_cast<std::size_t>(i)];
    return a.sensor ? *a.sensor : sensor;
  }
  /// Index of the agent named `name`, -1 when none is.
  int agent_index(const std::string& name) const;

  static constexpr int kMaxAgents = 8;
};

/// One scan: the position of agent `agent` (index into Mission::agents) at time step t and
/// the detections of its sensor (positions, metres).
struct Scan {
  int t = 0;
  int agent = 0;
  Vec2 agent_m = Vec2::Zero();
  std::vector<Vec2> detections_m;

  Validation validate() const;
};

/// An aircraft's position reported without a scan (an autopilot's telemetry): not a scan, so
/// it carries no negative information for the ground below it.
struct AgentPose {
  int agent = 0;
  Vec2 agent_m = Vec2::Zero();
};

/// The scans of one time step: one per agent that scanned (a subset of the team, each agent
/// at most once, in ascending agent order), all at the same t.
struct TeamScan {
  int t = 0;
  std::vector<Scan> scans;
  /// Positions of aircraft that did not scan this step (ascending agent order, none of
  /// `scans`): each becomes its aircraft's last known position for the plan, and the filter
  /// does not see it.
  std::vector<AgentPose> poses{};  // {}: TeamScan{t, {...}} initialises it without a warning
  /// Aircraft whose link is lost (no autopilot heartbeat): silent at this step's plan whatever
  /// their scans (MissionEngine, AgentStep::silent). Ascending, each once; a team's only.
  std::vector<int> link_lost{};

  /// A team scan of the one scan `s`.
  static TeamScan of(const Scan& s) { return TeamScan{s.t, {s}}; }
  /// Checks the scans against a team of `team_size` agents; pointers are into
  /// {"t", "scans": [...]}.
  Validation validate(int team_size) const;
};

/// An error of the team scan TeamScan::of(s) with the pointers of the one scan s
/// ("/scans/0/detections" -> "/detections"): for callers that were given a scan line.
ParamError as_scan_error(ParamError e);

}  // namespace unisat
