#include "server/runtime/mission_manager.h"

#include "api/formats/areas_csv.h"
#include "api/formats/tracks_csv.h"
#include "api/wire/mission_bundle.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <charconv>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <random>
#include <thread>

namespace unisat::server {

using json = nlohmann::json;
using api::ApiError;

namespace {

bool is_active(const std::string& state) { return state == "draft" || state == "running" || state == "paused"; }

ApiError not_found(const std::string& id) { return ApiError{404, "no mission with id '" + id + "'", ""}; }

/// Mission ids are not part of a mission's ticks, so they may come from the OS's entropy.
std::string new_id() {
  static std::mutex m;
  static std::mt19937_64 gen{std::random_device{}()};
  std::lock_guard lock(m);
  char buf[24];
  std::snprintf(buf, sizeof buf, "m-%016llx", static_cast<unsigned long long>(gen()));
  return buf;
}

std::string cursor_of(const db::MissionRow& r) { return std::to_string(r.created_ms) + "_" + r.id; }

std::optional<std::pair<std::int64_t, std::string>> parse_cursor(const std::string& c) {
  const auto us = c.find('_');
  if (us == std::string::npos || us == 0) return std::nullopt;
  std::int64_t ms = 0;
  const auto [p, ec] = std::from_chars(c.data(), c.data() + us, ms);
  if (ec != std::errc() || p != c.data() + us) return std::nullopt;
  return std::make_pair(ms, c.substr(us + 1));
}

/// The resource of a mission not loaded in memory (its duration and lineage are in its definition).
json stored_resource(const db::MissionRow& row) {
  const json d = json::parse(row.definition_json, nullptr, false);
  int duration = 0;
  std::string rerun_of;
  if (d.is_object()) {
    if (d.contains("duration") && d["duration"].is_number_integer()) duration = d["duration"].get<int>();
    if (d.contains("rerun_of") && d["rerun_of"].is_string()) rerun_of = d["rerun_of"].get<std::string>();
  }
  return mission_resource(row, duration, rerun_of);
}

}  // namespace

MissionManager::MissionManager(db::Store& store, Metrics& metrics, ManagerOptions options)
    : store_(store),
      metrics_(metrics),
      options_(options),
      pool_(static_cast<std::size_t>(options.workers > 0 ? options.workers
                                                         : std::max(1u, std::thread::hardware_concurrency()))) {}

MissionManager::~MissionManager() { shutdown(); }

SessionLimits MissionManager::session_limits() {
  SessionLimits l = options_.limits;
  l.watchdog = &watchdog_;
  return l;
}

std::optional<ApiError> MissionManager::over_budget(const api::MissionRequest& req, const std::string& prefix) const {
  const MissionCost cost =
      mission_cost(req.scenario, req.planner, req.planner_params, options_.limits.stored_particles);
  auto e = check_cost(cost, req.scenario, req.planner_params, options_.budget);
  if (!e) return std::nullopt;
  const std::string at = prefix + e->field;
  spdlog::info("mission refused: {} {}", at, e->reason);
  return ApiError{422, at + " " + e->reason, at};
}

void MissionManager::set_net_stats(NetStats s) {
  std::lock_guard lock(m_);
  net_ = std::move(s);
}

void MissionManager::set_db_checker(const DbChecker* checker) {
  std::lock_guard lock(m_);
  checker_ = checker;
}

void MissionManager::set_start_figures(StartFigures f) {
  std::lock_guard lock(m_);
  start_ = f;
}

void MissionManager::shutdown() {
  std::vector<std::shared_ptr<MissionSession>> all;
  {
    std::lock_guard lock(m_);
    if (shut_down_) return;
    shut_down_ = true;
    for (auto& [id, s] : sessions_) all.push_back(s);
  }
  maintenance_cv_.notify_all();
  // A retention step in progress ends first (one small transaction); the pass stops there.
  if (maintenance_.joinable()) maintenance_.join();
  std::vector<std::weak_ptr<ReplaySession>> replays;
  {
    std::lock_guard lock(m_);
    replays.swap(replays_);
  }
  for (auto& w : replays)
    if (auto r = w.lock()) r->shutdown();
  // Ticks in progress stop at the engine's next check instead of running to their end.
  for (auto& s : all) s->cancel_ticks();
  std::mutex dm;
  std::condition_variable cv;
  std::size_t left = all.size();
  for (auto& s : all)
    s->shutdown([&] {
      std::lock_guard lock(dm);
      if (--left == 0) cv.notify_all();
    });
  {
    std::unique_lock lock(dm);
    cv.wait(lock, [&] { return left == 0; });
  }
  pool_.join();
  std::lock_guard lock(m_);
  sessions_.clear();
  spdlog::info("missions: {} sessions shut down", all.size());
}

std::shared_ptr<MissionSession> MissionManager::find(const std::string& id, ApiError& err) {
  std::lock_guard lock(m_);
  if (shut_down_) {
    err = ApiError{503, "the server is shutting down", ""};
    return nullptr;
  }
  if (auto it = sessions_.find(id); it != sessions_.end()) return it->second;
  if (retiring_.count(id)) {
    err = ApiError{404, "mission '" + id + "' is being deleted by retention (--retain-days, --retain-missions, --retain-bytes)", ""};
    return nullptr;
  }
  auto row = store_.mission(id);
  if (!row) {
    err = not_found(id);
    return nullptr;
  }
  const json def = json::parse(row->definition_json, nullptr, false);
  auto req = def.is_discarded() ? std::variant<api::MissionRequest, ParamError>(ParamError{"", "not JSON"})
                                : api::mission_request_from_json(def);
  if (auto* e = std::get_if<ParamError>(&req)) {
    spdlog::error("mission {}: stored definition unreadable: {}: {}", id, e->field, e->reason);
    err = ApiError{500, "the stored definition of mission '" + id + "' cannot be read", ""};
    return nullptr;
  }
  auto s = std::make_shared<MissionSession>(std::move(*row), std::get<api::MissionRequest>(std::move(req)),
                                            pool_.get_executor(), store_, metrics_, session_limits());
  sessions_.emplace(id, s);
  return s;
}

api::JsonResult MissionManager::create(const api::MissionRequest& req) {
  if (auto e = over_budget(req, "")) return *e;
  {
    std::lock_guard lock(m_);
    if (shut_down_) return ApiError{503, "the server is shutting down", ""};
    std::size_t active = 0;
    for (const auto& [id, s] : sessions_) active += is_active(s->state()) ? 1 : 0;
    if (active >= options_.max_active)
      return ApiError{409, "the server already has " + std::to_string(active) +
                               " active missions (its limit); stop or finish one first", ""};
  }
  db::MissionRow row;
  row.name = req.scenario.name;
  row.state = "draft";
  row.source = api::source_name(req.source);
  row.planner = req.planner;
  row.seed = req.seed;
  row.scenario = req.scenario_name;
  row.definition_json = api::mission_request_to_json(req).dump();
  row.speed = req.speed;
  row.created_ms = row.updated_ms = now_ms();
  std::string err;
  for (int attempt = 0; attempt < 3; ++attempt) {
    row.id = new_id();
    err = store_.insert_mission(row);
    if (err.empty()) break;
  }
  if (!err.empty()) {
    spdlog::error("creating a mission failed: {}", err);
    return ApiError{503, "the mission could not be stored (database error); nothing was created", ""};
  }
  auto s = std::make_shared<MissionSession>(row, req, pool_.get_executor(), store_, metrics_, session_limits());
  {
    std::lock_guard lock(m_);
    sessions_.emplace(row.id, s);
  }
  spdlog::info("mission {} created: '{}', {} planner, {} source, seed {}", row.id, row.name, row.planner, row.source,
               row.seed);
  return s->resource();
}

api::JsonResult MissionManager::list(const api::MissionListQuery& q) {
  db::MissionFilter f;
  f.state = q.state;
  f.limit = q.limit + 1;
  if (q.cursor) {
    f.after = parse_cursor(*q.cursor);
    if (!f.after) return ApiError{422, "query parameter cursor is not a cursor this server gave out", "?cursor"};
  }
  auto rows = store_.missions(f);
  json out{{"missions", json::array()}, {"next", nullptr}};
  const std::size_t n = std::min(rows.size(), static_cast<std::size_t>(q.limit));
  for (std::size_t i = 0; i < n; ++i) {
    std::shared_ptr<MissionSession> live;
    {
      std::lock_guard lock(m_);
      if (auto it = sessions_.find(rows[i].id); it != sessions_.end()) live = it->second;
    }
    out["missions"].push_back(live ? live->resource() : stored_resource(rows[i]));
  }
  if (rows.size() > n) out["next"] = cursor_of(rows[n - 1]);
  return out;
}

api::JsonResult MissionManager::get(const std::string& id) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  return s->resource();
}

api::JsonResult MissionManager::remove(const std::string& id) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  const std::string st = s->state();
  if (st == "running" || st == "paused")
    return ApiError{409, "mission '" + id + "' is " + st + ": stop it before deleting it", ""};
  json before = s->resource();
  if (const std::string e = store_.delete_mission(id); e == db::kNoSuchMission) {
    return not_found(id);
  } else if (!e.empty()) {
    return ApiError{503, "mission '" + id + "' could not be deleted (database error); it is unchanged", ""};
  }
  {
    std::lock_guard lock(m_);
    sessions_.erase(id);
  }
  s->close_streams();
  spdlog::info("mission {} deleted", id);
  return before;
}

void MissionManager::act(const std::string& id, api::MissionAction a, std::optional<double> speed,
                         api::JsonDone done) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return done(err);
  // Starting a draft or bringing back an interrupted mission adds one to those running.
  if (a == api::MissionAction::Start || (a != api::MissionAction::Stop && s->state() == "interrupted")) {
    std::lock_guard lock(m_);
    std::size_t running = 0;
    for (const auto& [k, v] : sessions_) running += v->state() == "running" || v->state() == "paused" ? 1 : 0;
    if (running >= options_.max_active)
      return done(ApiError{409, "the server already runs " + std::to_string(running) + " missions (its limit)", ""});
  }
  s->act(a, speed, std::move(done));
}

api::Result<std::string> MissionManager::view(const std::string& id, api::MissionView v) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  return s->view(v);
}

api::JsonResult MissionManager::ticks(const std::string& id, int from, int to, int limit) {
  ApiError err;
  if (!find(id, err)) return err;
  auto rows = store_.ticks(id, from, to, limit + 1);
  json out{{"ticks", json::array()}, {"next", nullptr}};
  const std::size_t n = std::min(rows.size(), static_cast<std::size_t>(limit));
  for (std::size_t i = 0; i < n; ++i) out["ticks"].push_back(json::parse(rows[i].json));
  if (rows.size() > n) out["next"] = rows[n].t;
  return out;
}

api::JsonResult MissionManager::particles(const std::string& id, std::optional<int> tick, std::size_t max) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  if (!tick) {
    if (auto p = s->latest_particles(max)) return *p;
    return ApiError{404, "mission '" + id + "' has no ticks yet", "?tick"};
  }
  auto row = store_.tick(id, *tick);
  if (!row)
    return ApiError{404, "mission '" + id + "' has no tick " + std::to_string(*tick) + " (it has " +
                             std::to_string(s->ticks()) + ")", "?tick"};
  return stored_particle_frame(store_, id, *row, max);
}

void MissionManager::post_scan(const std::string& id, const nlohmann::json& body, api::JsonDone done) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return done(err);
  s->post_scan(body, std::move(done));
}

api::JsonResult MissionManager::post_pose(const std::string& id, const nlohmann::json& body) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  return s->post_pose(body);
}

api::JsonResult MissionManager::autopilot(const std::string& id) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  return s->autopilot().view(now_ms());
}

api::JsonResult MissionManager::change_autopilot(const std::string& id, const std::string& agent,
                                                 const api::AutopilotChange& c) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  if (s->request().source != api::MissionSource::Live)
    return ApiError{409, "mission '" + id + "' is simulated: its aircraft fly in the server, not on an autopilot link", ""};
  return s->autopilot().change(agent, c, now_ms());
}

api::JsonResult MissionManager::report_autopilot(const std::string& id, const std::string& agent,
                                                 const nlohmann::json& report) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  return s->autopilot().report(agent, report, now_ms());
}

api::WsUpgrade MissionManager::stream(const std::string& id, std::size_t particles) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return api::problem(err.status, err.detail, err.pointer);
  return s->stream(particles);
}

bool MissionManager::ready(std::string& why, json& body) const {
  const DbChecker* checker = nullptr;
  {
    std::lock_guard lock(m_);
    if (shut_down_) {
      why = "the server is shutting down";
      return false;
    }
    checker = checker_;
  }
  // The store is asked outside m_ (as metrics() does): its lock may be held by a long write
  // (an import), and the sessions must not wait for that behind a readiness probe.
  if (store_.schema_version() != db::current_schema_version()) {
    why = "the database is not migrated";
    return false;
  }
  if (store_.moved()) {
    why = "the database file " + store_.path() + " was moved or deleted while open: writes are refused";
    return false;
  }
  // A check in progress or one that found corruption does not make the server unready: it
  // serves what it can read meanwhile (docs/operations.md, Storage).
  const DbChecker::State st = checker ? checker->state() : DbChecker::State::Off;
  body = json{{"status", st == DbChecker::State::Checking  ? "checking"
                         : st == DbChecker::State::Corrupt ? "corrupt"
                                                           : "ready"}};
  body["db_check"] = checker ? checker->status() : json{{"state", "off"}};
  return true;
}

std::string MissionManager::metrics() const {
  std::map<std::string, int> by_state;
  for (const char* k : api::kMissionStates) by_state[k] = 0;
  // Every stored mission, in the state its session holds when it is loaded (which is ahead of
  // the stored one while a state waits to be stored).
  std::map<std::string, std::string> state_of;
  for (auto& [id, state] : store_.mission_states()) state_of[id] = std::move(state);
  NetStats net;
  const DbChecker* checker = nullptr;
  StartFigures start;
  {
    std::lock_guard lock(m_);
    for (const auto& [id, s] : sessions_) state_of[id] = s->state();
    net = net_;
    checker = checker_;
    start = start_;
  }
  for (const auto& [id, state] : state_of) ++by_state[state];
  std::string out;
  out += metric_line("unisat_ticks_total", "counter", "Ticks run and stored", static_cast<double>(metrics_.ticks.load()));
  out += metric_line("unisat_tick_failures_total", "counter", "Ticks that could not be stored",
                     static_cast<double>(metrics_.tick_failures.load()));
  out += metrics_.tick_seconds.render("unisat_tick_seconds", "Whole tick: engine, database and broadcast");
  out += metrics_.engine_seconds.render("unisat_engine_seconds", "Filter and planner time per tick");
  out += metrics_.filter_seconds.render("unisat_filter_seconds", "Filter update time per tick");
  out += metrics_.plan_seconds.render("unisat_plan_seconds", "Planning time per plan");
  out += metrics_.db_write_seconds.render("unisat_db_write_seconds", "Database write per tick");
  out += metric_line("unisat_db_bytes", "gauge", "Database size as of the last commit (pages in use, the WAL's included)",
                     static_cast<double>(store_.size_bytes()));
  out += "# HELP unisat_missions Missions by state (every stored one)\n# TYPE unisat_missions gauge\n";
  for (const auto& [k, v] : by_state) out += "unisat_missions{state=\"" + k + "\"} " + std::to_string(v) + "\n";
  out += "# HELP unisat_http_responses_total HTTP responses by status class\n# TYPE unisat_http_responses_total counter\n";
  for (int c = 1; c <= 5; ++c)
    out += "unisat_http_responses_total{class=\"" + std::to_string(c) + "xx\"} " +
           std::to_string(metrics_.http_by_class[static_cast<std::size_t>(c)].load()) + "\n";
  out += metrics_.render_routes();
  if (net.connections) out += metric_line("unisat_http_connections", "gauge", "Open connections", static_cast<double>(net.connections()));
  if (net.websockets) out += metric_line("unisat_websocket_clients", "gauge", "Open WebSocket clients", static_cast<double>(net.websockets()));
  if (net.dropped_frames)
    out += metric_line("unisat_dropped_frames_total", "counter", "Stream frames coalesced away for slow clients",
                       static_cast<double>(net.dropped_frames()));
  if (net.cot_sent)
    out += metric_line("unisat_cot_events_sent_total", "counter", "CoT events sent by --cot-push",
                       static_cast<double>(net.cot_sent()));
  if (net.cot_dropped)
    out += metric_line("unisat_cot_events_dropped_total", "counter", "CoT events --cot-push could not send",
                       static_cast<double>(net.cot_dropped()));
  out += metric_line("unisat_start_seconds", "gauge", "Process start to listening",
                     start.seconds);
  out += metric_line("unisat_db_start_pages_read", "gauge",
                     "Database pages read to start (open, migrate, mark interrupted): the schema's, not the history's",
                     static_cast<double>(start.pages_read));
  out += metric_line("unisat_db_file_bytes", "gauge", "The database file's pages (free ones included)",
                     static_cast<double>(store_.size_bytes()));
  out += metric_line("unisat_db_bytes_in_use", "gauge", "The database's pages that hold rows (what --retain-bytes bounds)",
                     static_cast<double>(store_.bytes_in_use()));
  out += retention_metrics();
  if (checker) out += checker->metrics();
  return out;
}

// ---- history ----

void MissionManager::drop_sessions(const std::vector<std::string>& ids) {
  std::vector<std::shared_ptr<MissionSession>> gone;
  {
    std::lock_guard lock(m_);
    for (const auto& id : ids) {
      if (auto it = sessions_.find(id); it != sessions_.end()) {
        gone.push_back(it->second);
        sessions_.erase(it);
      }
    }
  }
  for (auto& s : gone) s->close_streams();
}

api::WsUpgrade MissionManager::replay(const std::string& id, const api::ReplayQuery& q) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return api::problem(err.status, err.detail, err.pointer);
  ReplaySetup setup{id, s->request().scenario.mission.motion.dt, q,
                    [w = std::weak_ptr<MissionSession>(s)] {
                      const auto p = w.lock();
                      return p && p->state() == "running";
                    }};
  auto r = std::make_shared<ReplaySession>(std::move(setup), store_, pool_.get_executor());
  {
    std::lock_guard lock(m_);
    std::erase_if(replays_, [](const std::weak_ptr<ReplaySession>& w) { return w.expired(); });
    replays_.push_back(r);
  }
  return r->handlers();
}

api::JsonResult MissionManager::rerun(const std::string& id, const json& overrides) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  const api::MissionRequest& base = s->request();
  if (base.source != api::MissionSource::Simulated)
    return ApiError{409, "mission '" + id + "' is live: it has no simulated truth to fly again (rerun takes simulated missions)", ""};
  json def = api::mission_request_to_json(base);
  for (const char* k : {"planner", "speed", "name"})
    if (overrides.contains(k)) def[k] = overrides[k];
  if (const auto it = overrides.find("planner_params"); it != overrides.end()) {
    if (it->is_object())
      for (const auto& [k, v] : it->items()) def["planner_params"][k] = v;
    else
      def["planner_params"] = *it;  // the parser names what is wrong with it
  }
  if (!overrides.contains("name"))
    def["name"] = base.scenario.name + " (rerun, " + def.value("planner", base.planner) + ")";
  def["rerun_of"] = id;
  auto parsed = api::mission_request_from_json(def);
  if (auto* e = std::get_if<ParamError>(&parsed))
    return ApiError{422, e->field + " " + e->reason, e->field};
  return create(std::get<api::MissionRequest>(parsed));
}

api::Result<std::string> MissionManager::export_bundle(const std::string& id) {
  ApiError err;
  if (!find(id, err)) return err;
  const auto row = store_.mission(id);
  if (!row) return not_found(id);
  // Ticks only grow while a mission runs: everything up to the row's last tick is a
  // consistent snapshot even when more ticks are stored meanwhile.
  const int last = row->ticks - 1;
  api::BundleMission m{row->name,  row->state, row->source, row->planner,    row->scenario,
                       row->error, row->seed,  row->speed,  row->created_ms, row->updated_ms};
  api::BundleWriter w(m, row->definition_json);
  for (const auto& sc : store_.scans(id))
    if (sc.t <= last) w.add_scan(api::BundleScan{sc.t, sc.json});
  store_.for_each_tick(id, 0, last, [&](const db::TickRow& r) {
    api::BundleTick bt{r.t, r.at_ms, r.agent_x, r.agent_y, r.action, r.entropy, r.ospa2, r.estimates, r.json, {}, {}};
    for (auto& p : store_.stored_particles(id, r.t)) bt.particles.push_back(api::BundleParticles{p.label, p.count, p.blob});
    bt.clouds = store_.cloud_labels(id, r.t);
    w.add_tick(bt);
    return true;
  });
  for (const auto& e : store_.events(id))
    if (e.t <= last) w.add_event(api::BundleEvent{e.t, e.at_ms, e.kind, e.json});
  return std::move(w).finish();
}

api::JsonResult MissionManager::import_bundle(const api::MissionBundle& b) {
  if (auto e = over_budget(b.request, "/definition")) return *e;
  {
    std::lock_guard lock(m_);
    if (shut_down_) return ApiError{503, "the server is shutting down", ""};
  }
  db::MissionImport imp;
  db::MissionRow& row = imp.row;
  row.name = b.mission.name;
  row.state = b.mission.state;
  // A mission that was going when it was exported continues here only when resumed.
  if (is_active(row.state) && !(row.state == "draft" && b.ticks.empty())) row.state = "interrupted";
  row.source = b.mission.source;
  row.planner = b.mission.planner;
  row.seed = b.mission.seed;
  row.scenario = b.mission.scenario;
  row.definition_json = b.definition_json;
  row.speed = b.mission.speed;
  row.created_ms = b.mission.created_ms;
  row.updated_ms = now_ms();  // retention counts from the import
  row.ticks = b.ticks.empty() ? 0 : b.ticks.back().t + 1;
  row.error = b.mission.error;
  for (const auto& sc : b.scans) imp.scans.push_back(db::ScanRow{sc.t, sc.json});
  db::CloudThinner thinner;  // a bundle of version 1 or 2 has every cloud of every tick, as floats
  for (const auto& t : b.ticks) {
    db::ImportTick it;
    it.tick = db::TickRow{t.t, t.at_ms, t.agent_x, t.agent_y, t.action, t.entropy, t.ospa2, t.estimates, t.json};
    if (b.float_clouds) {
      std::vector<db::TickCloud> clouds;
      for (const auto& p : t.particles) {
        clouds.push_back(db::TickCloud{p.label, p.count, p.blob});
        it.clouds.push_back(p.label);
      }
      for (auto& k : thinner.keep(t.t, clouds)) it.particles.push_back(db::ParticleRow{std::move(k.label), k.count, std::move(k.blob)});
    } else {
      for (const auto& p : t.particles) it.particles.push_back(db::ParticleRow{p.label, p.count, p.blob});
      it.clouds = t.clouds;
    }
    imp.ticks.push_back(std::move(it));
  }
  for (const auto& e : b.events) imp.events.push_back(db::EventRow{0, e.t, e.at_ms, e.kind, e.json});
  imp.events.push_back(db::EventRow{0, -1, row.updated_ms, "imported",
                                    json{{"type", "imported"}, {"state", row.state}, {"ticks", b.ticks.size()}}.dump()});
  std::string err;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a new id when one is taken
    row.id = new_id();
    err = store_.import_mission(imp);
    if (err.empty()) break;
  }
  if (!err.empty()) {
    spdlog::error("importing a mission failed: {}", err);
    return ApiError{503, "the mission could not be stored (database error); nothing was imported", ""};
  }
  spdlog::info("mission {} imported: '{}', {} ticks, state {}", row.id, row.name, b.ticks.size(), row.state);
  ApiError ferr;
  auto s = find(row.id, ferr);
  if (!s) return ferr;
  return s->resource();
}

api::Result<std::string> MissionManager::ticks_csv(const std::string& id, const std::string& header,
                                                   void (*append)(std::string&, const json&, double)) {
  ApiError err;
  auto s = find(id, err);
  if (!s) return err;
  const double dt = s->request().scenario.mission.motion.dt;
  std::string out = header;
  store_.for_each_tick(id, 0, INT_MAX, [&](const db::TickRow& r) {
    append(out, json::parse(r.json), dt);
    return true;
  });
  return out;
}

api::Result<std::string> MissionManager::areas_csv(const std::string& id) {
  return ticks_csv(id, api::areas_csv_header(), api::append_areas_csv);
}

api::Result<std::string> MissionManager::tracks_csv(const std::string& id) {
  return ticks_csv(id, api::tracks_csv_header(), api::append_tracks_csv);
}

api::Result<std::string> MissionManager::definition(const std::string& id) {
  // From the store alone: no need to load the mission's session to answer it.
  auto row = store_.mission(id);
  if (!row) return not_found(id);
  return row->definition_json;
}

api::Result<api::TickSnapshot> MissionManager::snapshot(const std::string& id, std::optional<int> t) {
  auto row = store_.mission(id);
  if (!row) return not_found(id);
  api::TickSnapshot snap{json::parse(row->definition_json), json(), std::nullopt};
  const auto range = store_.tick_range(id);
  if (!t && range) t = range->second;
  if (t) {
    const auto tick = store_.tick(id, *t);
    if (!tick) return ApiError{404, "mission '" + id + "' has no stored tick " + std::to_string(*t), "?t"};
    snap.tick = json::parse(tick->json);
    // The mission's start: its first stored tick's time less that tick's t dt.
    const auto first = !range || range->first == *t ? tick : store_.tick(id, range->first);
    if (first) {
      double dt_s = 1.0;
      if (const auto m = snap.definition.find("motion"); m != snap.definition.end() && m->is_object())
        dt_s = m->value("dt", 1.0);
      snap.start_ms = first->at_ms - static_cast<std::int64_t>(std::llround(first->t * dt_s * 1000.0));
    }
  }
  return snap;
}

}  // namespace unisat::server
