// Cursor on Target (CoT 2.0) events of a tick's estimates, for TAK and other C2 systems: one
// event per estimate, as one line of XML (no declaration, no wrapper: a pusher sends each line
// as one datagram, or the lines one after the other on a stream).
//
//   <event version="2.0" uid="unisat-<mission_id>-<label>" type="a-u-G" how="m-f"
//          time="T" start="T" stale="T + stale_s">
//     <point lat=".." lon=".." hae="9999999.0" ce=".." le="9999999.0"/>
//     <detail><contact callsign="<mission name> <label>"/><remarks><label> r=<r></remarks></detail></event>
//
// After the estimates, one event per aircraft of the team (api/wire/tick_team.h), friendly air UAV:
//
//   <event version="2.0" uid="unisat-<mission_id>-agent-<name>" type="a-f-A-M-F-Q" how="m-g" ...>
//     <point lat=".." lon=".." hae="9999999.0" ce="9999999.0" le="9999999.0"/>
//     <detail><contact callsign="<mission name> <name>"/><remarks><name> <action></remarks></detail></event>
//
// The events of a tick, one per line, are not one XML document (there is no root element):
// over HTTP they are kCotEventsMediaType, a stream of complete <event> documents, as TAK's
// stream inputs read them.
//
// Conventions. uid is stable for a label over a mission, so a receiver moves the same marker
// tick after tick. type a-u-G: an atom of unknown affiliation on the ground; how m-f: machine,
// fused (a filter's estimate). The contact's callsign, what TAK shows beside the marker, is the
// mission's name and the label ("base c0:1"; the label alone without a name). Times are ISO 8601
// UTC with milliseconds and a Z ("2024-05-01T12:00:00.250Z"), time = start = time_ms (the tick's
// own time for a stored tick, api/routes/geo_export.h), stale = start + stale_s. lat and lon are
// the estimate's mean through the tangent plane at the origin (api/formats/geodetic.h), WGS84 degrees to
// 1e-9 degree. hae and le are unknown (the mission is planar): 9999999.0, CoT's "unknown".
// ce (m) is the 1-sigma radius of the position covariance's larger eigenvalue, as the CoT
// event schema defines an error-valued ce,
//
//   ce = sqrt(lambda_max),   lambda_max = (a + d) / 2 + sqrt(((a - d) / 2)^2 + b^2)
//
// for cov = [[a, b], [b, d]] m^2: the circle holding the 1-sigma ellipse. kCotCeSigmas is the
// factor, so that choice is one constant. An unknown (non-finite)
// covariance gives ce 9999999.0. There is no <track>: the tick carries no velocity.
// Attribute values and text are XML-escaped (& < > " ' as entities, tab and line breaks as
// character references, other control characters, which XML 1.0 cannot carry, as U+FFFD).
//
// `tick` and `estimate` are stored messages (api/wire/tick_json.h), trusted to have that shape.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "api/formats/geodetic.h"

namespace unisat::api {

/// ce = kCotCeSigmas * sqrt(lambda_max).
inline constexpr double kCotCeSigmas = 1.0;
/// CoT's value for an unknown hae, ce or le.
inline constexpr const char* kCotUnknown = "9999999.0";

/// The media type of a body of events one per line (GET .../tracks?format=cot): a sequence of
/// XML documents, not one, so not application/xml.
inline constexpr const char* kCotEventsMediaType = "application/vnd.unisat.cot-events; charset=utf-8";

/// Which mission the events are of: its id (in every uid) and its name (in the callsigns).
struct CotMission {
  std::string id;
  std::string name;  ///< "" when the mission has none
};

/// One event (no line break) for one estimate of a tick at `time_ms`; nullopt when its mean is
/// not finite. `stale_s` must be finite and >= 0.
std::optional<std::string> cot_event(const GeoOrigin& origin, const nlohmann::json& estimate,
                                     const CotMission& mission, std::int64_t time_ms, double stale_s);
/// The events of every estimate of `tick` with a finite mean, then of every aircraft of the
/// team, each followed by "\n".
std::string cot_events(const GeoOrigin& origin, const nlohmann::json& tick, const CotMission& mission,
                       std::int64_t time_ms, double stale_s);

/// `ms` (milliseconds since 1970-01-01T00:00:00Z, years 0..9999) as "YYYY-MM-DDThh:mm:ss.sssZ".
std::string iso8601_utc_ms(std::int64_t ms);
/// `s` escaped for an XML attribute value or text.
std::string xml_escape(const std::string& s);

}  // namespace unisat::api
