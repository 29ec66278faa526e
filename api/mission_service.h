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

#include "api/mission_request.h"
#include "api/ws_connection.h"
#include "engine/mission.h"

namespace unisat::api {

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

/// Every state a mission can be in (server/mission_session.h has the transitions).
inline constexpr const char* kMissionStates[] = {"draft",   "running", "paused",     "finished",
                                                 "stopped", "failed",  "interrupted"};

enum class MissionView { Belief, Tracks, Plan };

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
  /// A particle frame (api/tick_json.h) of tick `tick` (the latest when absent).
  virtual JsonResult particles(const std::string& id, std::optional<int> tick, std::size_t max) = 0;
  /// Live missions: {"tick": <tick message>, "plan": <plan view>} (api/tick_json.h).
  virtual void post_scan(const std::string& id, const Scan& scan, JsonDone done) = 0;
  /// The tick stream of a mission, `particles` points per label per frame (0 = none).
  virtual WsUpgrade stream(const std::string& id, std::size_t particles) = 0;
  virtual std::size_t max_stream_particles() const = 0;

  virtual bool ready(std::string& why) const = 0;
  /// Prometheus text exposition.
  virtual std::string metrics() const = 0;
};

}  // namespace unisat::api
