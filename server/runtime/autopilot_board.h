// A live mission's autopilot links as the server knows them, per aircraft: its link (from the
// definition's "autopilots", changed at run time), whether the autopilot follows the plan
// (the operator's switch, off at start), what the bridge (server/mavlink/) last reported (the link's
// state, the vehicle, the last upload), its last pose, and the plan in force in WGS84 for the
// bridge to upload. The server speaks no MAVLink: the bridge reads this board and reports to
// it through the API (docs/autopilot.md).
//
// Link states: "none" (no link configured), "waiting" (configured, no vehicle heard yet, or no
// bridge report yet), "up" (the bridge hears the vehicle's HEARTBEAT), "lost" (the bridge
// reports no HEARTBEAT for its timeout, or a bridge that had reported "up" sent no report for
// kBridgeTimeout). A lost aircraft of a team is silent at the next plan (TeamScan::link_lost).
//
// Thread-safe (its own lock): the routes read and write it from any thread; the session
// completes each tick's scans from it on its strand and gives it each published tick's plans.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api/wire/mission_request.h"
#include "api/routes/mission_service.h"

namespace unisat::server {

class AutopilotBoard {
 public:
  /// A bridge that reported "up" and then nothing for this long has lost the link.
  static constexpr std::chrono::milliseconds kBridgeTimeout{5000};

  explicit AutopilotBoard(const api::MissionRequest& req);

  /// GET /missions/{id}/autopilot: {"bridge_timeout_s", "aircraft": [{"agent", "link", "alt",
  /// "follow", "state", "since", "reported", "bridge", "pose", "plan", "plan_error"?}]}.
  nlohmann::json view(std::int64_t now_ms);
  /// The aircraft after an operator's change (PUT); 422 for an unknown aircraft.
  api::JsonResult change(const std::string& agent, const api::AutopilotChange& c, std::int64_t now_ms);
  /// The aircraft after the bridge's report; 422 for an unknown aircraft, 409 for one with no link.
  api::JsonResult report(const std::string& agent, nlohmann::json report, std::int64_t now_ms);
  void pose(const api::PoseReport& p, std::int64_t now_ms);
  /// A team's tick: adds to `scan` the poses reported since they were last used of the aircraft
  /// that do not scan in it (unless it already poses them) and the aircraft whose link is lost
  /// now (to those it names). Nothing for a team of one.
  void complete(TeamScan& scan, std::int64_t now_ms);
  /// After the tick of `scan` was stored: its poses are used.
  void used(const TeamScan& scan);
  /// The plans in force of a published tick message.
  void set_plans(const nlohmann::json& tick);

 private:
  struct Aircraft {
    std::string name;
    std::optional<std::string> link;
    std::optional<double> alt_m;
    bool follow = false;
    nlohmann::json report;          ///< the bridge's last report, null before the first
    std::int64_t report_ms = 0;
    bool was_up = false;            ///< reported "up" since the link was configured
    std::string shown;              ///< the state last shown, for "since"
    std::int64_t since_ms = 0;
    nlohmann::json pose;            ///< the last pose, null before the first
    bool pose_fresh = false;        ///< not used by a tick yet
    Vec2 pose_m = Vec2::Zero();
    nlohmann::json plan;            ///< the plan in force in the frame: {"planned_at", "from", "waypoints"}
  };
  /// The link's state now; keeps `shown` and `since` up to date.
  std::string state_of(Aircraft& a, std::int64_t now_ms) const;
  nlohmann::json aircraft_view(Aircraft& a, std::int64_t now_ms) const;
  int index(const std::string& agent) const;

  const std::optional<api::GeoOrigin> origin_;
  const int team_size_;
  mutable std::mutex m_;
  std::vector<Aircraft> aircraft_;
};

}  // namespace unisat::server
