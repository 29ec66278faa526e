// The geodetic exports of a mission's tick, as HTTP answers: GET .../tracks?format=geojson
// (RFC 7946, application/geo+json: tracks with their 2-sigma ellipses, the search area and
// the clusters; api/formats/tracks_geojson.h), .../tracks?format=cot (Cursor on Target events, one
// per line, kCotEventsMediaType; api/formats/cot.h) and .../plan?format=geojson (the chosen path and every candidate).
// .../plan?format=qgc|wpl gives the plan in force as a file an autopilot loads (api/formats/plan_files.h).
// They need the mission's geodetic origin ("origin" in its definition): 409 without one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "api/routes/http_message.h"
#include "api/routes/mission_service.h"

namespace unisat::api {

enum class GeoView { Tracks, Plan };

/// Seconds a CoT event stays valid after its time (its `stale`).
inline constexpr double kCotStaleSeconds = 5.0;

/// The time of the snapshot's tick (ms since 1970, UTC): the mission's start plus t dt (dt is
/// the definition's motion.dt), so that a stored tick exported later keeps its own time; unset
/// without a tick.
std::optional<std::int64_t> tick_time_ms(const TickSnapshot& snap);

/// The answer for `format` ("geojson" or "cot"; cot only for Tracks) of mission `id`'s snapshot.
/// CoT events carry the tick's time (tick_time_ms) and go stale kCotStaleSeconds after it; `now_ms`
/// is used for a snapshot without that time.
HttpResponse geo_export(const TickSnapshot& snap, const std::string& id, GeoView view, const std::string& format,
                        std::int64_t now_ms);

/// Highest flight altitude of a plan file (m above home).
inline constexpr double kMaxPlanAltM = 10000.0;

/// The answer for `format` "qgc" (a QGroundControl .plan, application/json) or "wpl" (QGC WPL
/// 110 text) of mission `id`'s snapshot, as an attachment named after the mission. `alt_m`:
/// metres above home; absent, the origin's alt. `agent`: the aircraft of the team whose plan
/// it is (its name; null: the first), the file then named "<id>-<name>" for a team. 409 without
/// an origin or without a plan yet, 422 (?alt) when the altitude so found is not above 0,
/// 422 (?agent) for a name the mission has no aircraft of.
HttpResponse plan_file_export(const TickSnapshot& snap, const std::string& id, const std::string& format,
                              std::optional<double> alt_m, const std::string* agent = nullptr);

}  // namespace unisat::api
