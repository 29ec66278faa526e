// Cursor on Target (CoT 2.0) events of a tick's estimates, for TAK and other C2 systems: one
// event per estimate, as one line of XML (no declaration, no wrapper: a pusher sends each line
// as one datagram, or the lines one after the other on a stream).
//
//   <event version="2.0" uid="unisat-<mission_id>-<label>" type="a-u-G" how="m-f"
//          time="T" start="T" stale="T + stale_s">
//     <point lat=".." lon=".." hae="9999999.0" ce=".." le="9999999.0"/>
//     <detail><remarks><label> r=<r></remarks></detail></event>
//
// Conventions. uid is stable for a label over a mission, so a receiver moves the same marker
// tick after tick. type a-u-G: an atom of unknown affiliation on the ground; how m-f: machine,
// fused (a filter's estimate). Times are ISO 8601 UTC with milliseconds and a Z
// ("2024-05-01T12:00:00.250Z"), time = start = now_ms, stale = start + stale_s. lat and lon are
// the estimate's mean through the tangent plane at the origin (api/geodetic.h), WGS84 degrees to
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
// `tick` and `estimate` are stored messages (api/tick_json.h), trusted to have that shape.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "api/geodetic.h"

namespace unisat::api {

/// ce = kCotCeSigmas * sqrt(lambda_max).
inline constexpr double kCotCeSigmas = 1.0;
/// CoT's value for an unknown hae, ce or le.
inline constexpr const char* kCotUnknown = "9999999.0";

/// One event (no line break) for one estimate of a tick; nullopt when its mean is not finite.
/// `stale_s` must be finite and >= 0.
std::optional<std::string> cot_event(const GeoOrigin& origin, const nlohmann::json& estimate,
                                     const std::string& mission_id, std::int64_t now_ms,
                                     double stale_s);
/// The events of every estimate of `tick` with a finite mean, each followed by "\n".
std::string cot_events(const GeoOrigin& origin, const nlohmann::json& tick,
                       const std::string& mission_id, std::int64_t now_ms, double stale_s);

/// `ms` (milliseconds since 1970-01-01T00:00:00Z, years 0..9999) as "YYYY-MM-DDThh:mm:ss.sssZ".
std::string iso8601_utc_ms(std::int64_t ms);
/// `s` escaped for an XML attribute value or text.
std::string xml_escape(const std::string& s);

}  // namespace unisat::api
