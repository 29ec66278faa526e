#include "api/wire/tick_team.h"

#include <cstdlib>
#include <limits>

namespace unisat::api {
namespace {

using json = nlohmann::json;

double number(const json& v) { return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN(); }

TickAircraft aircraft(const json& a, std::string name) {
  TickAircraft out;
  out.name = std::move(name);
  const json& p = a.at("agent");
  out.pos = Vec2(number(p.at("x")), number(p.at("y")));
  out.action_name = a.value("action_name", "");
  out.plan = &a.at("plan");
  return out;
}

}  // namespace

std::vector<TickAircraft> tick_aircraft(const json& tick) {
  std::vector<TickAircraft> out;
  if (const auto it = tick.find("agents"); it != tick.end() && it->is_array()) {
    for (const json& a : *it) out.push_back(aircraft(a, a.value("name", "")));
    return out;
  }
  if (tick.contains("agent")) out.push_back(aircraft(tick, "uav1"));
  return out;
}

double heading_of(const std::string& action_name) {
  const std::string prefix = "heading ";
  if (action_name.rfind(prefix, 0) != 0) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double h = std::strtod(action_name.c_str() + prefix.size(), &end);
  return end && *end == '\0' ? h : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace unisat::api
