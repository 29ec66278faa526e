// The server's missions: creates them, finds them (in memory, or loaded from the database
// on first use after a restart), and answers the mission routes (api::MissionService).
// Missions tick on a worker pool of their own, each on its strand; the I/O threads only
// post to them.
#pragma once

#include <boost/asio/thread_pool.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "api/routes/mission_service.h"
#include "db/store.h"
#include "engine/loop/mission_cost.h"
#include "server/runtime/db_checker.h"
#include "server/runtime/mission_session.h"
#include "server/runtime/replay_session.h"
#include "server/runtime/tick_watchdog.h"
#include "server/telemetry/metrics.h"

namespace unisat::server {

struct ManagerOptions {
  SessionLimits limits;  ///< limits.tick_timeout is the tick deadline (the manager's watchdog holds it)
  /// What one mission may cost (engine/loop/mission_cost.h): a definition over it is refused
  /// with 422 at create, re-run and import, before anything is stored.
  CostBudget budget;
  std::size_t max_active = 64;  ///< missions in draft, running or paused at once
  int workers = 0;              ///< mission worker threads; 0 = hardware concurrency
  /// Retention of ended missions (finished, stopped, failed, interrupted): deleted, with all
  /// their rows, when not updated for this long, and/or beyond the newest `retain_count`.
  std::optional<std::chrono::milliseconds> retain_age;
  std::optional<int> retain_count;
  /// A byte budget of the database's pages in use (db::Store::bytes_in_use): over it, the
  /// oldest finished, stopped or failed missions lose their particle rows first, then whole
  /// missions go, oldest first, until it holds; running, paused, interrupted and draft ones
  /// are never touched.
  std::optional<std::int64_t> retain_bytes;
  /// Retention runs on a thread of its own, off the start path: once start_maintenance() is
  /// called (after the server listens), then every retention_period; a mission is deleted a
  /// few ticks at a time (retention_step_ticks a transaction), so that ticks being stored
  /// wait for one small step at most.
  std::chrono::milliseconds retention_period{std::chrono::hours(1)};
  int retention_step_ticks = 64;
};

/// What the server did to start, for /metrics (cli_serve.cpp measures it).
struct StartFigures {
  double seconds = 0.0;          ///< process start to listening
  std::int64_t pages_read = -1;  ///< database pages read by then (open, migrate, interrupted)
};

/// Figures the manager cannot see itself (the HTTP server's), for /metrics.
struct NetStats {
  std::function<std::size_t()> connections, websockets;
  std::function<std::uint64_t()> dropped_frames;
  std::function<std::uint64_t()> cot_sent, cot_dropped;  ///< the CoT push, when configured
};

class MissionManager : public api::MissionService {
 public:
  MissionManager(db::Store& store, Metrics& metrics, ManagerOptions options);
  ~MissionManager() override;

  /// Every tick in progress is cancelled (not stored: a resume recomputes it); running and
  /// paused missions are marked interrupted. Then the workers stop. Idempotent.
  void shutdown();
  void set_net_stats(NetStats s);
  /// The background integrity check, for /readyz and /metrics (nullptr: none).
  void set_db_checker(const DbChecker* checker);
  void set_start_figures(StartFigures f);
  /// Starts the retention thread (when a retention option is set): a pass now, then every
  /// retention_period. Called once the server listens.
  void start_maintenance();

  api::JsonResult create(const api::MissionRequest& req) override;
  api::JsonResult list(const api::MissionListQuery& q) override;
  api::JsonResult get(const std::string& id) override;
  api::JsonResult remove(const std::string& id) override;
  void act(const std::string& id, api::MissionAction a, std::optional<double> speed, api::JsonDone done) override;
  api::Result<std::string> view(const std::string& id, api::MissionView v) override;
  api::JsonResult ticks(const std::string& id, int from, int to, int limit) override;
  api::JsonResult particles(const std::string& id, std::optional<int> tick, std::size_t max) override;
  void post_scan(const std::string& id, const nlohmann::json& body, api::JsonDone done) override;
  api::JsonResult post_pose(const std::string& id, const nlohmann::json& body) override;
  api::JsonResult autopilot(const std::string& id) override;
  api::JsonResult change_autopilot(const std::string& id, const std::string& agent, const api::AutopilotChange& c) override;
  api::JsonResult report_autopilot(const std::string& id, const std::string& agent, const nlohmann::json& report) override;
  api::WsUpgrade stream(const std::string& id, std::size_t particles) override;
  api::WsUpgrade replay(const std::string& id, const api::ReplayQuery& q) override;
  api::JsonResult rerun(const std::string& id, const nlohmann::json& overrides) override;
  api::Result<std::string> export_bundle(const std::string& id) override;
  api::JsonResult import_bundle(const api::MissionBundle& bundle) override;
  api::Result<std::string> tracks_csv(const std::string& id) override;
  api::Result<std::string> areas_csv(const std::string& id) override;
  api::Result<std::string> definition(const std::string& id) override;
  api::Result<api::TickSnapshot> snapshot(const std::string& id, std::optional<int> t) override;
  std::size_t max_stream_particles() const override { return options_.limits.stored_particles; }
  bool ready(std::string& why, nlohmann::json& body) const override;
  std::string metrics() const override;

  /// One retention pass now, on the calling thread; returns the ids deleted.
  std::vector<std::string> apply_retention();

 private:
  void maintenance_loop();
  bool stopping() const;
  /// Deletes mission `id` a step at a time (unless it became active or the server stops);
  /// true when it is gone.
  bool retire(const std::string& id, const std::vector<std::string>& states, const char* why);
  /// Removes the particle rows of mission `id` a step at a time; true when none is left.
  bool strip_particles(const std::string& id, const std::vector<std::string>& states);
  /// Takes mission `id` out of reach for a retention (its session dropped, find() refusing
  /// it); false when it is loaded and active.
  bool begin_retire(const std::string& id);
  void end_retire(const std::string& id);
  /// The unisat_retention_* lines of /metrics.
  std::string retention_metrics() const;
  /// Forgets deleted missions' sessions and closes their streams.
  void drop_sessions(const std::vector<std::string>& ids);
  /// The session of mission `id`, loading it from the database when needed; nullptr and
  /// `err` when there is none (404) or its stored definition cannot be read (500).
  std::shared_ptr<MissionSession> find(const std::string& id, api::ApiError& err);
  /// `header` and then `append` of every stored tick of mission `id` (the CSV exports).
  api::Result<std::string> ticks_csv(const std::string& id, const std::string& header,
                                     void (*append)(std::string&, const nlohmann::json&, double));

  /// The request's cost against the budget: a 422 naming the field, or nothing.
  std::optional<api::ApiError> over_budget(const api::MissionRequest& req, const std::string& prefix) const;
  SessionLimits session_limits();

  db::Store& store_;
  Metrics& metrics_;
  const ManagerOptions options_;
  TickWatchdog watchdog_;  ///< before pool_: the workers' ticks arm it until they are joined
  boost::asio::thread_pool pool_;
  mutable std::mutex m_;
  std::map<std::string, std::shared_ptr<MissionSession>> sessions_;
  std::vector<std::weak_ptr<ReplaySession>> replays_;
  std::set<std::string> retiring_;  ///< missions a retention is deleting (find() refuses them)
  std::condition_variable maintenance_cv_;  ///< with m_: wakes the retention thread at shutdown
  std::thread maintenance_;
  NetStats net_;
  const DbChecker* checker_ = nullptr;
  StartFigures start_;
  bool shut_down_ = false;
  struct RetentionCounts {
    std::atomic<std::uint64_t> passes{0}, by_age{0}, by_count{0}, by_bytes{0}, particle_removals{0}, rows{0},
        failures{0};
  };
  RetentionCounts retention_;
};

}  // namespace unisat::server
