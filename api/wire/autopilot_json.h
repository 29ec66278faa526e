// A live mission's autopilot links (MAVLink, carried by the bridge in server/mavlink/): the wire
// formats of the definition's "autopilots", of an operator's change at run time, of the
// bridge's reports and of a pose without a scan, each validated with the JSON pointer of
// what is wrong. The server keeps the state (server/runtime/autopilot_board.h); the bridge
// speaks MAVLink.
//
//   definition  "autopilots": [{"agent"?: NAME (a team of one: its aircraft), "link": URL,
//                               "alt"?: M (above home; default the origin's alt)}]
//   change      {"link"?: URL | null, "alt"?: M | null, "follow"?: bool}
//   report      {"link": "waiting" | "up" | "lost", "listening"?: URL, "error"?: TEXT,
//                "vehicle"?: {"system", "component", "autopilot", "type", "mode",
//                             "mission_mode", "armed"},
//                "upload"?: {"planned_at", "items", "state": "sending" | "accepted" | "failed",
//                            "error"?, "resent"?}}
//   pose        {"agent"?: NAME, "position": {"lat", "lon", "alt"?}, "heading"?: DEG}
//               or {"agent"?: NAME, "pose": {"x", "y"}, "heading"?: DEG}
// A link URL: udpin://HOST:PORT, udpout://HOST:PORT, tcpout://HOST:PORT (tcp:// is the same),
// tcpin://HOST:PORT or serial:///dev/NAME:BAUD (server/mavlink/src/link.mjs reads the same grammar).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "api/formats/geodetic.h"
#include "engine/core/param_error.h"
#include "engine/models/mission.h"

namespace unisat::api {

/// One aircraft's link as a definition gives it.
struct AutopilotConfig {
  int agent = 0;             ///< index into the mission's agents
  std::string link;          ///< a link URL
  std::optional<double> alt_m;  ///< waypoints' altitude above home; unset: the origin's alt
};

/// Why `url` is not a link URL, or nullopt when it is one.
std::optional<std::string> link_url_error(const std::string& url);

/// The definition's "autopilots" (pointer `at`); each aircraft at most once.
std::variant<std::vector<AutopilotConfig>, ParamError> autopilots_from_json(const nlohmann::json& j, const Mission& m,
                                                                            const std::string& at);
nlohmann::json autopilots_to_json(const std::vector<AutopilotConfig>& a, const Mission& m);

/// An operator's change of one aircraft's link at run time: each field absent = unchanged;
/// a null link or alt removes it.
struct AutopilotChange {
  std::optional<std::optional<std::string>> link;
  std::optional<std::optional<double>> alt_m;
  std::optional<bool> follow;
};
std::variant<AutopilotChange, ParamError> autopilot_change_from_json(const nlohmann::json& j);

/// The bridge's report, checked field by field and given back as it will be shown.
std::variant<nlohmann::json, ParamError> autopilot_report_from_json(const nlohmann::json& j);

/// A pose without a scan, in the mission's frame.
struct PoseReport {
  int agent = 0;
  Vec2 pose_m = Vec2::Zero();
  std::optional<GeoPoint> position;  ///< as reported (WGS84), when it came as lat/lon
  std::optional<double> heading_deg;
};
/// `origin` is needed for a "position" (409-worthy without it: the error's field is
/// "/position" and its reason says so).
std::variant<PoseReport, ParamError> pose_from_json(const nlohmann::json& j, const Mission& m,
                                                    const std::optional<GeoOrigin>& origin);

}  // namespace unisat::api
