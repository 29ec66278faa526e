// One mission in the server: its state machine, its engine (a Simulation for simulated
// missions, a MissionEngine fed by posted scans for live ones), its pacing, its subscribers,
// and the latest tick's views. Every change runs on the mission's strand of the worker pool
// (never on an I/O thread); readers (views, resource) take a short lock on cached strings.
//
// States: draft -> running <-> paused -> finished | stopped | failed | interrupted.
//   start  draft -> running          pause  running -> paused
//   resume paused -> running         stop   draft | running | paused | interrupted -> stopped
//   step   draft | paused -> paused, one tick (simulated only)
//   resume interrupted -> running (after a restart: the engine is rebuilt from the stored
//          definition, seed and scans, and continues exactly as if it had not stopped)
// A live mission ticks once per posted scan while running. A tick that cannot be stored
// fails the mission (event "error"); other missions go on.
//
// Defined in mission_session.cpp (views, state machine, streams, shutdown),
// mission_session_commands.cpp (act, post_scan), mission_session_ticks.cpp (the tick loop:
// pacing, the guarded tick, publishing) and mission_session_engine.cpp (the engine built and
// rebuilt from the stored inputs).
#pragma once

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "api/routes/mission_service.h"
#include "api/wire/tick_json.h"
#include "db/cloud_blob.h"
#include "db/store.h"
#include "engine/loop/mission_engine.h"
#include "engine/simulation/simulation.h"
#include "server/runtime/autopilot_board.h"
#include "server/telemetry/metrics.h"

namespace unisat::server {

struct SessionLimits {
  std::size_t stored_particles = 256;  ///< points per label in the database and the stream's cap
  std::size_t clients = 128;           ///< WebSocket subscribers per mission
  /// The tick deadline (--tick-timeout): a tick still computing after it is cancelled and
  /// its mission fails. Needs `watchdog`; without one, ticks have no deadline.
  std::chrono::milliseconds tick_timeout{5000};
  class TickWatchdog* watchdog = nullptr;
  /// Called on the mission's strand after each tick is stored and sent (the CoT push);
  /// empty = nothing. Must not block.
  std::function<void(const std::string& id, const api::MissionRequest& req, const nlohmann::json& tick)> on_tick;
};

/// Unix milliseconds now.
std::int64_t now_ms();
/// "2026-12-13T12:35:19.123Z".
std::string iso_time(std::int64_t ms);
/// Particle samples of a stored tick: the clouds a replay draws (Store::particles, decoded to
/// the stream's float32 triples), with each label's r from the tick's LMB.
std::vector<api::ParticleSample> stored_samples(const nlohmann::json& tick, const std::vector<db::ParticleRow>& rows);
/// The rows a tick stores of its clouds (db/cloud_blob.h: the thinner keeps those that moved),
/// and the labels of them all in `clouds`.
std::vector<db::ParticleRow> thinned_rows(db::CloudThinner& thinner, int t, const std::vector<api::ParticleSample>& samples,
                                          std::vector<std::string>& clouds);
/// The mission resource of a stored row (api/routes/mission_service.h); `duration` in steps,
/// `rerun_of` the mission it re-runs or "".
nlohmann::json mission_resource(const db::MissionRow& row, int duration, const std::string& rerun_of = "");

class MissionSession : public std::enable_shared_from_this<MissionSession> {
 public:
  using Executor = boost::asio::thread_pool::executor_type;

  /// `row` as stored; `req` parsed from row.definition_json.
  MissionSession(db::MissionRow row, api::MissionRequest req, Executor ex, db::Store& store, Metrics& metrics,
                 SessionLimits limits);
  ~MissionSession();

  const std::string& id() const { return id_; }
  /// The mission resource (api/routes/mission_service.h).
  nlohmann::json resource() const;
  std::string state() const;
  const api::MissionRequest& request() const { return req_; }

  void act(api::MissionAction a, std::optional<double> speed, api::JsonDone done);
  void post_scan(const nlohmann::json& body, api::JsonDone done);
  /// A pose without a scan (api/wire/autopilot_json.h): the aircraft's last known position at the
  /// next tick; live missions, running or paused.
  api::JsonResult post_pose(const nlohmann::json& body);
  /// The mission's autopilot links (live missions; a simulated one's has no links).
  AutopilotBoard& autopilot() { return board_; }
  api::WsUpgrade stream(std::size_t particles);
  /// The latest tick's view; 404-free: a mission without ticks gives {"t": null, ...}.
  std::string view(api::MissionView v) const;
  /// The latest tick's particle frame cut to `max`, or nullopt before the first tick.
  std::optional<nlohmann::json> latest_particles(std::size_t max) const;
  int ticks() const;

  /// Tells every stream client the mission is gone and closes it (after a delete).
  void close_streams();

  /// Cancels the tick in progress, if any (from any thread): it is not stored, and no tick
  /// starts after it. shutdown() then marks the mission interrupted; resume recomputes it.
  void cancel_ticks();
  /// Stops pacing and marks a running or paused mission interrupted (a tick in progress
  /// finishes first, or stops at once after cancel_ticks()); then calls `done` (from the strand).
  void shutdown(std::function<void()> done);

 private:
  struct Latest {
    int t = -1;
    std::string tick_text;  ///< the tick message
    std::string belief, tracks, plan;
    std::vector<api::ParticleSample> particles;
  };
  struct Subscriber {
    std::shared_ptr<api::WsConnection> conn;  ///< held until the socket closes
    std::size_t particles = 0;
  };

  // On the strand.
  void set_state(const std::string& to, const std::string& reason, const std::string& error = "");
  /// Stores row_'s state and unstored_event_; on failure tries again every kStateRetry until
  /// both are stored or the server shuts down, so that a mission failed by a full disk is
  /// still "failed" after a restart once there is room again.
  void store_state();
  /// Writes `row`'s state and unstored_event_ to the store; the store's error or "".
  std::string write_state(const db::MissionRow& row);
  /// After a write of `state`: done, or logged and tried again (store_state) in kStateRetry.
  void state_written(const std::string& e, const std::string& state);
  static constexpr std::chrono::seconds kStateRetry{2};
  bool ensure_engine(std::string& error);
  /// A new engine brought to the state after the last stored tick by replaying the mission's
  /// inputs; false (and `error`, no engine) when the replay does not give the stored ticks.
  bool rebuild_engine(std::string& error);
  bool replay_stored(std::string& error);  ///< rebuild_engine's work; throws what the engine throws
  /// True when the engine has run the mission's whole duration.
  bool engine_done() const;
  /// Why the engine is done: the stop rule that fired (and at which tick), or the duration.
  std::string done_reason() const;
  void run_ticks();  ///< starts a running simulated mission's pacing
  void pace(std::uint64_t epoch);
  /// One simulated tick; false when the mission can no longer tick (failed or finished, or
  /// its tick was cancelled: tick_error_ then says what to answer).
  bool tick_simulated();
  enum class TickEnd { Done, Deadline, Shutdown, Failed };
  /// Runs `work` (one engine step of tick t) under the deadline and the shutdown's cancel
  /// flag, catching what the engine throws. Anything but Done has discarded the engine, failed
  /// the mission (Deadline, Failed) and set tick_error_ to the answer for the caller.
  TickEnd guarded_tick(int t, const std::function<void(const std::atomic<bool>*)>& work);
  /// Stores and publishes a tick; false (mission failed) when storing failed. `tick_out`
  /// gets the tick message for a caller that answers with it.
  bool publish(const EngineStep& step, const TeamScan& scans, const std::vector<TruthObject>* truth,
               std::optional<double> ospa2, nlohmann::json* tick_out = nullptr);
  void broadcast_event(const std::string& text);
  /// Finishes the mission (done_reason()) once engine_done().
  void finish_if_done();

  const std::string id_;
  const api::MissionRequest req_;
  boost::asio::strand<Executor> strand_;
  boost::asio::steady_timer timer_;
  boost::asio::steady_timer state_retry_;
  bool state_unstored_ = false;  ///< row_'s state is not in the store yet
  std::string unstored_event_;   ///< the state event still to store, or ""
  db::Store& store_;
  Metrics& metrics_;
  const SessionLimits limits_;
  AutopilotBoard board_;

  // Engine, only touched on the strand.
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<MissionEngine> live_;
  std::vector<AgentModel> agents_;  ///< the team's models (action names), with the engine
  db::CloudThinner thinner_;        ///< which clouds the ticks store (on the strand)
  std::chrono::steady_clock::time_point next_due_;
  std::uint64_t pacing_epoch_ = 0;  ///< bumps when pacing restarts, so a stale timer does nothing
  bool shutting_down_ = false;
  std::optional<api::ApiError> tick_error_;  ///< why the last tick did not complete

  // The cancel flags the engine reads: cancel_ for the tick in progress (set by the watchdog,
  // with deadline_hit_, or by cancel_ticks), stopping_ once the server shuts down.
  std::mutex cancel_m_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> deadline_hit_{false};
  std::atomic<bool> stopping_{false};

  mutable std::mutex m_;  // guards row_, latest_, subs_
  db::MissionRow row_;
  Latest latest_;
  std::vector<Subscriber> subs_;
};

}  // namespace unisat::server
