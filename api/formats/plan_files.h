// The plan in force as files an autopilot's ground station loads: a QGroundControl `.plan`
// (JSON) and the `QGC WPL 110` waypoint list (text; Mission Planner and ArduPilot read it).
// GET .../plan?format=qgc|wpl (api/routes/geo_export.h) answers with them.
//
// Both hold, in order: the home position (plan.from, the agent's position when the plan was
// made, at the origin's alt), a takeoff (MAV_CMD_NAV_TAKEOFF, 22) at plan.from, then one
// MAV_CMD_NAV_WAYPOINT (16) per waypoint of the chosen trajectory (plan.waypoints). Positions
// go from local metres to WGS84 through the tangent plane at the origin, as GeoJSON's do
// (api/formats/geodetic.h), written with 9 decimals of a degree (0.1 mm). Takeoff and waypoints are
// in MAV_FRAME_GLOBAL_RELATIVE_ALT (3): `alt_m` metres above the home position. The home
// position is absolute (frame 0, the origin's alt: height above the WGS84 ellipsoid, which
// the ground station reads as above mean sea level; it replaces it with the vehicle's own
// home on upload).
//
// .plan (QGroundControl's documented file format, version 1; mission version 2):
//   {"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
//    "mission": {"version": 2, "firmwareType": 0 (generic), "vehicleType": 2 (quadrotor),
//                "cruiseSpeed", "hoverSpeed" (the definition's agent speed, m/s),
//                "globalPlanAltitudeMode": 1, "plannedHomePosition": [lat, lon, alt],
//                "items": [{"type": "SimpleItem", "autoContinue": true, "command", "doJumpId"
//                           (1, 2, ...), "frame": 3, "params": [p1, p2, p3, p4 (null: yaw
//                           unchanged), lat, lon, alt], "Altitude", "AltitudeMode": 1,
//                           "AMSLAltAboveTerrain": null}, ...]},
//    "geoFence": {"version": 2, "circles": [], "polygons": []},
//    "rallyPoints": {"version": 2, "points": []}}
// WPL: the line "QGC WPL 110", then one line per item (home first, index 0) of 12 fields
// separated by tabs: INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE
// (CURRENT is 1 on the home line only; P4, the yaw, is 0), each line ending in "\r\n"
// (Mission Planner writes CRLF; ArduPilot and QGroundControl read either).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "api/formats/geodetic.h"

namespace unisat::api {

inline constexpr int kMavCmdNavWaypoint = 16;
inline constexpr int kMavCmdNavTakeoff = 22;
inline constexpr int kMavFrameGlobal = 0;
inline constexpr int kMavFrameGlobalRelativeAlt = 3;

/// `plan` is a stored tick's non-null "plan" ({"from", "waypoints", ...}); `cruise_mps` the
/// agent's speed. Throws nlohmann::json::exception when it lacks those fields.
nlohmann::json qgc_plan(const GeoOrigin& origin, const nlohmann::json& plan, double alt_m, double cruise_mps);
std::string wpl_plan(const GeoOrigin& origin, const nlohmann::json& plan, double alt_m);

/// What the MAVLink bridge uploads (server/mavlink/): the same waypoints as the files, without home
/// and takeoff (the server never takes off), as [{"lat", "lon"}] (9 decimals); a plan with
/// no waypoint (stay) gives its `from`, where the aircraft holds.
nlohmann::json autopilot_waypoints(const GeoOrigin& origin, const nlohmann::json& plan);

}  // namespace unisat::api
