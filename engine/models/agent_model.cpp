#include "engine/models/agent_model.h"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace unisat {

Validation AgentParams::validate(const Workspace& ws) const {
  if (name.empty() || name.size() > 64) return ParamError{"/name", "must be a text of 1 to 64 characters"};
  for (const unsigned char ch : name)
    if (ch < 0x20 || ch == 0x7f) return ParamError{"/name", "must not hold control characters"};
  if (!is_finite(start_m.x()) || !is_finite(start_m.y()))
    return ParamError{"/start", "must be two finite numbers"};
  if (!ws.contains(start_m)) return ParamError{"/start", "must lie inside the workspace"};
  if (!is_finite(speed_mps) || speed_mps < 0.0)
    return ParamError{"/speed", "must be a finite number >= 0"};
  if (headings < 1 || headings > 360) return ParamError{"/headings", "must be an integer in 1..360"};
  if (sensor)
    if (auto e = sensor->validate()) return e->prefixed("/sensor");
  return std::nullopt;
}

AgentModel::AgentModel(const AgentParams& p, const Workspace& ws, double dt_s)
    : p_(p), ws_(ws), dt_s_(dt_s) {}

double AgentModel::heading_rad(Action a) const {
  assert(a >= 0 && a < num_actions());
  if (a == 0) return 0.0;
  return 2.0 * std::numbers::pi * (a - 1) / p_.headings;
}

double AgentModel::compass_heading_deg(Action a) const {
  assert(a > 0 && a < num_actions());
  // The plane's angle is from east (x), counter-clockwise; a compass heading is from north
  // (y), clockwise: 90 - angle, in [0, 360). Computed from the action's index in whole
  // multiples of 360 / headings, so that 12 headings give exactly 0, 30, ..., 330.
  double deg = 90.0 - 360.0 * (a - 1) / p_.headings;
  while (deg < 0.0) deg += 360.0;
  while (deg >= 360.0) deg -= 360.0;
  return deg;
}

std::string AgentModel::action_name(Action a) const {
  if (a == 0) return "stay";
  char buf[32];
  std::snprintf(buf, sizeof buf, "heading %g", compass_heading_deg(a));
  return buf;
}

Vec2 AgentModel::step(const Vec2& pos, Action a) const {
  if (a == 0) return pos;
  const double h = heading_rad(a);
  const double d = p_.speed_mps * dt_s_;
  return ws_.clamp(pos + d * Vec2(std::cos(h), std::sin(h)));
}

std::vector<Vec2> AgentModel::trajectory(const Vec2& pos, Action a, int steps) const {
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  Vec2 p = pos;
  for (int i = 0; i < steps; ++i) {
    p = step(p, a);
    out.push_back(p);
  }
  return out;
}

}  // namespace unisat
