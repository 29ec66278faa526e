#include "engine/models/mission.h"

namespace unisat {

Validation Mission::validate() const {
  if (auto e = workspace.validate()) return e->prefixed("/workspace");
  if (prior.clusters.empty()) return ParamError{"/clusters", "must hold at least one cluster"};
  if (auto e = prior.validate()) return e;
  if (auto e = motion.validate()) return e->prefixed("/motion");
  if (!is_finite(survival) || survival <= 0.0 || survival > 1.0)
    return ParamError{"/survival", "must be in (0, 1]"};
  if (!is_finite(prior_survival) || prior_survival <= 0.0 || prior_survival > 1.0)
    return ParamError{"/prior_survival", "must be in (0, 1]"};
  if (auto e = sensor.validate()) return e->prefixed("/sensor");
  if (auto e = birth.validate()) return e->prefixed("/birth");
  for (std::size_t i = 0; i < birth.places_m.size(); ++i)
    if (!workspace.contains(birth.places_m[i]))
      return ParamError{"/birth/places/" + std::to_string(i), "must lie inside the workspace"};
  if (agents.empty()) return ParamError{"/agents", "must hold at least one agent"};
  if (agents.size() > static_cast<std::size_t>(kMaxAgents))
    return ParamError{"/agents", "must hold at most " + std::to_string(kMaxAgents) + " agents"};
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string at = "/agents/" + std::to_string(i);
    if (auto e = agents[i].validate(workspace)) return e->prefixed(at);
    for (std::size_t k = 0; k < i; ++k)
      if (agents[k].name == agents[i].name)
        return ParamError{at + "/name", "repeats the name of agent " + std::to_string(k) + " (\"" + agents[i].name + "\")"};
  }
  if (auto e = filter.validate()) return e->prefixed("/filter");
  if (duration_steps < 1 || duration_steps > 1000000)
    return ParamError{"/duration", "must be an integer in 1..1000000"};
  if (auto e = stop.validate()) return e->prefixed("/stop");
  return std::nullopt;
}

int Mission::agent_index(const std::string& name) const {
  for (std::size_t i = 0; i < agents.size(); ++i)
    if (agents[i].name == name) return static_cast<int>(i);
  return -1;
}

Validation TeamScan::validate(int team_size) const {
  if (t < 0) return ParamError{"/t", "must be >= 0"};
  if (scans.empty()) return ParamError{"/scans", "must hold at least one scan"};
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const std::string at = "/scans/" + std::to_string(i);
    const Scan& s = scans[i];
    if (s.agent < 0 || s.agent >= team_size) return ParamError{at + "/agent", "is not an agent of the mission"};
    if (i > 0 && s.agent <= scans[i - 1].agent)
      return ParamError{at + "/agent", s.agent == scans[i - 1].agent ? "scans twice in one tick" : "is out of the team's order"};
    if (s.t != t) return ParamError{at + "/t", "must be the tick's time " + std::to_string(t)};
    if (auto e = s.validate()) {
      // The scan's own pointers are into a one-agent scan ("/agent" is its pose there).
      if (e->field == "/agent") return ParamError{at + "/agent_pose", e->reason};
      return e->prefixed(at);
    }
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string at = "/poses/" + std::to_string(i);
    const AgentPose& p = poses[i];
    if (p.agent < 0 || p.agent >= team_size) return ParamError{at + "/agent", "is not an agent of the mission"};
    if (i > 0 && p.agent <= poses[i - 1].agent)
      return ParamError{at + "/agent", p.agent == poses[i - 1].agent ? "has two poses in one tick" : "is out of the team's order"};
    for (const Scan& s : scans)
      if (s.agent == p.agent) return ParamError{at + "/agent", "also scans in this tick (its scan holds its pose)"};
    if (!is_finite(p.agent_m.x()) || !is_finite(p.agent_m.y())) return ParamError{at + "/agent_pose", "must hold finite x and y"};
  }
  for (std::size_t i = 0; i < link_lost.size(); ++i) {
    const std::string at = "/link_lost/" + std::to_string(i);
    if (link_lost[i] < 0 || link_lost[i] >= team_size) return ParamError{at, "is not an agent of the mission"};
    if (i > 0 && link_lost[i] <= link_lost[i - 1]) return ParamError{at, "is named twice or out of the team's order"};
  }
  return std::nullopt;
}

ParamError as_scan_error(ParamError e) {
  const std::string first = "/scans/0";
  if (e.field.rfind(first, 0) == 0 && (e.field.size() == first.size() || e.field[first.size()] == '/'))
    e.field = e.field.substr(first.size());
  return e;
}

Validation Scan::validate() const {
  if (t < 0) return ParamError{"/t", "must be >= 0"};
  if (!is_finite(agent_m.x()) || !is_finite(agent_m.y()))
    return ParamError{"/agent", "must hold finite x and y"};
  if (detections_m.size() > 10000) return ParamError{"/detections", "has more than 10000 detections"};
  for (std::size_t j = 0; j < detections_m.size(); ++j)
    if (!is_finite(detections_m[j].x()) || !is_finite(detections_m[j].y()))
      return ParamError{"/detections/" + std::to_string(j), "must be two finite numbers"};
  return std::nullopt;
}

}  // namespace unisat
