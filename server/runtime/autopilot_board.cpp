#include "server/runtime/autopilot_board.h"

#include <algorithm>

#include "api/formats/plan_files.h"
#include "server/runtime/mission_session.h"

namespace unisat::server {

using json = nlohmann::json;
using api::ApiError;

AutopilotBoard::AutopilotBoard(const api::MissionRequest& req)
    : origin_(req.origin), team_size_(req.scenario.mission.team_size()) {
  for (const auto& agent : req.scenario.mission.agents) {
    Aircraft a;
    a.name = agent.name;
    aircraft_.push_back(std::move(a));
  }
  for (const auto& c : req.autopilots) {
    Aircraft& a = aircraft_[static_cast<std::size_t>(c.agent)];
    a.link = c.link;
    a.alt_m = c.alt_m;
  }
}

int AutopilotBoard::index(const std::string& agent) const {
  for (std::size_t i = 0; i < aircraft_.size(); ++i)
    if (aircraft_[i].name == agent) return static_cast<int>(i);
  return -1;
}

std::string AutopilotBoard::state_of(Aircraft& a, std::int64_t now_ms) const {
  std::string s;
  if (!a.link)
    s = "none";
  else if (a.report.is_null())
    s = "waiting";
  else if (now_ms - a.report_ms > kBridgeTimeout.count())
    s = a.was_up ? "lost" : "waiting";
  else
    s = a.report.at("link").get<std::string>();
  if (s != a.shown) {
    a.shown = s;
    a.since_ms = now_ms;
  }
  return s;
}

json AutopilotBoard::aircraft_view(Aircraft& a, std::int64_t now_ms) const {
  const std::string state = state_of(a, now_ms);
  json v{{"agent", a.name},
         {"link", a.link ? json(*a.link) : json(nullptr)},
         {"alt", a.alt_m ? json(*a.alt_m) : json(nullptr)},
         {"follow", a.follow},
         {"state", state},
         {"since", iso_time(a.since_ms)},
         {"reported", a.report.is_null() ? json(nullptr) : json(iso_time(a.report_ms))},
         {"bridge", a.report},
         {"pose", a.pose},
         {"plan", nullptr}};
  if (!a.report.is_null() && now_ms - a.report_ms > kBridgeTimeout.count())
    v["bridge_silent"] = true;  // what the bridge said last is old news
  if (!a.plan.is_null() && origin_) {
    const double alt = a.alt_m.value_or(origin_->alt);
    if (!(alt > 0.0)) {
      v["plan_error"] = "the waypoints' altitude would be " + std::to_string(alt) +
                        " m above home (the origin's alt): set this aircraft's alt";
    } else {
      v["plan"] = {{"planned_at", a.plan.at("planned_at")},
                   {"alt", alt},
                   {"waypoints", api::autopilot_waypoints(*origin_, a.plan)}};
    }
  }
  return v;
}

json AutopilotBoard::view(std::int64_t now_ms) {
  std::lock_guard lock(m_);
  json list = json::array();
  for (auto& a : aircraft_) list.push_back(aircraft_view(a, now_ms));
  return {{"bridge_timeout_s", std::chrono::duration<double>(kBridgeTimeout).count()}, {"aircraft", std::move(list)}};
}

api::JsonResult AutopilotBoard::change(const std::string& agent, const api::AutopilotChange& c, std::int64_t now_ms) {
  std::lock_guard lock(m_);
  const int i = index(agent);
  if (i < 0) return ApiError{404, "the mission has no aircraft named '" + agent + "'", ""};
  Aircraft& a = aircraft_[static_cast<std::size_t>(i)];
  if (c.link && *c.link != a.link) {
    a.link = *c.link;
    a.report = nullptr;  // a new link: nothing heard on it yet
    a.was_up = false;
  }
  if (c.alt_m) a.alt_m = *c.alt_m;
  if (c.follow) {
    if (*c.follow && !a.link) return ApiError{409, "aircraft " + a.name + " has no link: give it one first", "/follow"};
    a.follow = *c.follow;
  }
  if (!a.link) a.follow = false;
  return aircraft_view(a, now_ms);
}

api::JsonResult AutopilotBoard::report(const std::string& agent, json report, std::int64_t now_ms) {
  std::lock_guard lock(m_);
  const int i = index(agent);
  if (i < 0) return ApiError{404, "the mission has no aircraft named '" + agent + "'", ""};
  Aircraft& a = aircraft_[static_cast<std::size_t>(i)];
  if (!a.link) return ApiError{409, "aircraft " + a.name + " has no link (it was removed): nothing to report", ""};
  // An upload keeps showing until the bridge reports another one.
  if (!report.contains("upload") && a.report.is_object() && a.report.contains("upload"))
    report["upload"] = a.report.at("upload");
  if (report.at("link") == "up") a.was_up = true;
  a.report = std::move(report);
  a.report_ms = now_ms;
  return aircraft_view(a, now_ms);
}

void AutopilotBoard::pose(const api::PoseReport& p, std::int64_t now_ms) {
  std::lock_guard lock(m_);
  Aircraft& a = aircraft_[static_cast<std::size_t>(p.agent)];
  json v{{"x", p.pose_m.x()}, {"y", p.pose_m.y()}, {"at", iso_time(now_ms)}};
  if (p.position) {
    v["lat"] = p.position->lat;
    v["lon"] = p.position->lon;
    v["alt"] = p.position->alt;
  }
  if (p.heading_deg) v["heading"] = *p.heading_deg;
  a.pose = std::move(v);
  a.pose_m = p.pose_m;
  a.pose_fresh = true;
}

void AutopilotBoard::complete(TeamScan& scan, std::int64_t now_ms) {
  if (team_size_ < 2) return;
  std::lock_guard lock(m_);
  const auto scans = [&](int i) {
    return std::any_of(scan.scans.begin(), scan.scans.end(), [i](const Scan& s) { return s.agent == i; }) ||
           std::any_of(scan.poses.begin(), scan.poses.end(), [i](const AgentPose& p) { return p.agent == i; });
  };
  for (int i = 0; i < team_size_; ++i) {
    Aircraft& a = aircraft_[static_cast<std::size_t>(i)];
    if (a.pose_fresh && !scans(i)) scan.poses.push_back(AgentPose{i, a.pose_m});
    if (state_of(a, now_ms) == "lost" && std::find(scan.link_lost.begin(), scan.link_lost.end(), i) == scan.link_lost.end())
      scan.link_lost.push_back(i);
  }
  std::sort(scan.poses.begin(), scan.poses.end(), [](const AgentPose& x, const AgentPose& y) { return x.agent < y.agent; });
  std::sort(scan.link_lost.begin(), scan.link_lost.end());
}

void AutopilotBoard::used(const TeamScan& scan) {
  std::lock_guard lock(m_);
  for (const Scan& s : scan.scans) aircraft_[static_cast<std::size_t>(s.agent)].pose_fresh = false;
  for (const AgentPose& p : scan.poses) aircraft_[static_cast<std::size_t>(p.agent)].pose_fresh = false;
}

void AutopilotBoard::set_plans(const json& tick) {
  std::lock_guard lock(m_);
  const auto keep = [](const json& plan) {
    if (!plan.is_object() || !plan.contains("waypoints") || !plan.contains("from")) return json(nullptr);
    return json{{"planned_at", plan.value("planned_at", 0)}, {"from", plan.at("from")}, {"waypoints", plan.at("waypoints")}};
  };
  if (tick.contains("agents")) {
    const json& agents = tick.at("agents");
    for (std::size_t i = 0; i < aircraft_.size() && i < agents.size(); ++i) aircraft_[i].plan = keep(agents[i].value("plan", json()));
  } else if (!aircraft_.empty()) {
    aircraft_[0].plan = keep(tick.value("plan", json()));
  }
}

}  // namespace unisat::server
