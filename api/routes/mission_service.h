// What the mission routes need from the server, as an interface: api/ holds the routes and
// their wire format, server/ implements this with its sessions and the database. Results
// are wire JSON or an ApiError (becomes a problem+json answer).
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "api/routes/ws_connection.h"
#include "api/wire/mission_request.h"
#include "engine/models/mission.h"

namespace unisat::api {

struct MissionBundle;  // api/wire/mission_bundle.h (which uses kMissionStates from here)

struct ApiError {
  int status = 500;
  std::string detail;
  std::string pointer;  ///< offending field, or ""
};

template <class T>
using Result = std::variant<T, ApiError>;
using JsonResult = Result<nlohmann::json>;
/// Called exactly once, from any thread.
using JsonDone = std::function<void(JsonResult)>;

struct MissionListQuery {
  std::optional<std::string> state;   ///< one of the mission states
  std::optional<std::string> cursor;  ///< the "next" of the previous page
  int limit = 50;
};

/// Every state a mission can be in (server/runtime/mission_session.h has the transitions).
inline constexpr const char* kMissionStates[] = {"draft",   "running", "paused",     "finished",
                                                 "stopped", "failed",  "interrupted"};

enum class MissionView { Belief, Tracks, Plan };

/// A mission's definition and one of its ticks, as stored.
struct TickSnapshot {
  nlohmann::json definition;
  nlohmann::json tick;  ///< null when the mission has no tick yet
  /// The mission's start (ms since 1970, UTC): the time its first stored tick was stored, less
  /// that tick's t dt; the time of tick t is start + t dt. Unset when it has no tick.
  std::optional<std::int64_t> start_ms;
};

/// GET /missions/{id}/replay: where to start, how fast, which way (api/routes/replay_command.h has
/// the commands the socket then takes).
struct ReplayQuery {
  std::optional<int> from;    ///< tick to start at
  std::optional<double> at;   ///< or mission time in seconds (t * dt); neither: the first tick
  double speed = 1.0;         ///< times mission time: 1 = one tick per dt seconds
  bool reverse = false;       ///< play backwards (a start of neither from nor at: the last tick)
  std::size_t particles = 0;  ///< particle points per label per frame (0 = no particle frames)
};

/// Mission actions: POST /missions/{id}/ACTION.
enum class MissionAction { Start, Pause, Resume, Step, Stop };

class MissionService {
 public:
  virtual ~MissionService() = default;
  /// 201-worthy mission resource: {"id", "name", "state", "source", "planner", "seed",
  /// "scenario", "speed", "duration", "ticks", "created", "updated", "error"?}.
  virtual JsonResult create(const MissionRequest& req) = 0;
  /// {"missions": [...], "next": CURSOR or null}, oldest first.
  virtual JsonResult list(const MissionListQuery& q) = 0;
  virtual JsonResult get(const std::string& id) = 0;
  /// The mission resource as it was, after deleting it and all its rows.
  virtual JsonResult remove(const std::string& id) = 0;
  /// The mission resource after the action (Step: {"mission", "tick"}). `speed` with
  /// Start/Resume changes the pace.
  virtual void act(const std::string& id, MissionAction a, std::optional<double> speed, JsonDone done) = 0;
  /// The view as JSON text (kept rendered: the hot read path does not parse or dump).
  virtual Result<std::string> view(const std::string& id, MissionView v) = 0;
  /// {"ticks": [...], "next": T or null}
  virtual JsonResult ticks(const std::string& id, int from, int to, int limit) = 0;
  /// A particle frame (api/wire/tick_json.h) of tick `tick` (the latest when absent).
  virtual JsonResult particles(const std::string& id, std::optional<int> tick, std::size_t max) = 0;
  /// Live missions: the body is a scan of the mission's team (api/wire/mission_json.h
  /// team_scan_from_json; a bad one is a 422 naming its field); answers {"tick": <tick
  /// message>, "plan": <plan view>} (api/wire/tick_json.h).
  virtual void post_scan(const std::string& id, const nlohmann::json& body, JsonDone done) = 0;
  /// A pose without a scan (api/wire/autopilot_json.h pose_from_json): the aircraft's last known
  /// position for the next plan, no filter update. Answers {"agent", "pose": {"x", "y"}}.
  virtual JsonResult post_pose(const std::string& id, const nlohmann::json& body) = 0;
  /// The mission's autopilot links: {"bridge_timeout_s", "aircraft": [...]}
  /// (server/runtime/autopilot_board.h).
  virtual JsonResult autopilot(const std::string& id) = 0;
  /// An operator's change of one aircraft's link or of "follow the plan"; the aircraft after it.
  virtual JsonResult change_autopilot(const std::string& id, const std::string& agent, const AutopilotChange& c) = 0;
  /// The bridge's report on one aircraft's link (api/wire/autopilot_json.h); the aircraft after it.
  virtual JsonResult report_autopilot(const std::string& id, const std::string& agent, const nlohmann::json& report) = 0;
  /// The tick stream of a mission, `particles` points per label per frame (0 = none).
  virtual WsUpgrade stream(const std::string& id, std::size_t particles) = 0;
  /// A replay of the stored ticks: the same tick messages and particle frames as the live
  /// stream sent, read from the database only, paced by mission time.
  virtual WsUpgrade replay(const std::string& id, const ReplayQuery& q) = 0;

  /// A new simulated draft mission on the same definition, truth and seed, with the fields of
  /// `overrides` ({"planner"?, "planner_params"? (merged over the stored ones), "speed"?,
  /// "name"?}) replacing the stored ones. Pointers in errors are into `overrides`.
  virtual JsonResult rerun(const std::string& id, const nlohmann::json& overrides) = 0;
  /// The whole mission as one bundle (api/wire/mission_bundle.h), as JSON text.
  virtual Result<std::string> export_bundle(const std::string& id) = 0;
  /// Stores a parsed bundle as a new mission (new id; an active state becomes interrupted, so
  /// it can be resumed) in one transaction; the mission resource.
  virtual JsonResult import_bundle(const MissionBundle& bundle) = 0;
  /// Every estimate of every stored tick as CSV (api/formats/tracks_csv.h).
  virtual Result<std::string> tracks_csv(const std::string& id) = 0;
  /// The search readout of every stored tick as CSV (api/formats/areas_csv.h).
  virtual Result<std::string> areas_csv(const std::string& id) = 0;
  /// The mission's stored definition (every default filled in), JSON text.
  virtual Result<std::string> definition(const std::string& id) = 0;
  /// The stored definition and stored tick `t` (the latest when absent; null before the
  /// first), for the exports that need both (GeoJSON, CoT). 404 for an unknown tick.
  virtual Result<TickSnapshot> snapshot(const std::string& id, std::optional<int> t) = 0;
  virtual std::size_t max_stream_particles() const = 0;

  /// Whether the server is ready (503 with `why` when not); when ready, `body` is the answer
  /// of /readyz: {"status": "ready"|"checking"|"corrupt", "db_check": {...}}.
  virtual bool ready(std::string& why, nlohmann::json& body) const = 0;
  /// Prometheus text exposition.
  virtual std::string metrics() const = 0;
};

}  // namespace unisat::api
