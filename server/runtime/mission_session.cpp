#include "server/runtime/mission_session.h"

#include "server/telemetry/log_format.h"

#include <spdlog/spdlog.h>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <ctime>
#include <new>

#include "api/wire/mission_json.h"
#include "engine/core/cancel.h"
#include "server/runtime/tick_watchdog.h"

namespace unisat::server {

namespace asio = boost::asio;
using json = nlohmann::json;
using api::ApiError;
using api::MissionAction;
using api::MissionSource;

std::int64_t now_ms() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

std::string iso_time(std::int64_t ms) {
  const std::time_t s = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

json mission_resource(const db::MissionRow& row, int duration, const std::string& rerun_of) {
  json j{{"id", row.id},
         {"name", row.name},
         {"state", row.state},
         {"source", row.source},
         {"planner", row.planner},
         {"seed", row.seed},
         {"scenario", row.scenario.empty() ? json() : json(row.scenario)},
         {"speed", row.speed},
         {"duration", duration},
         {"ticks", row.ticks},
         {"created", iso_time(row.created_ms)},
         {"updated", iso_time(row.updated_ms)}};
  if (!row.error.empty()) j["error"] = row.error;
  if (!rerun_of.empty()) j["rerun_of"] = rerun_of;
  return j;
}

std::vector<api::ParticleSample> stored_samples(const json& tick, const std::vector<db::ParticleRow>& rows) {
  std::vector<api::ParticleSample> out;
  for (const auto& r : rows) {
    api::ParticleSample s{r.label, 0.0, r.count, r.blob};
    for (const auto& c : tick.at("lmb"))
      if (c.at("label") == r.label) s.r = c.at("r").get<double>();
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

ApiError conflict(const std::string& detail) { return ApiError{409, detail, ""}; }

std::string action_name(MissionAction a) {
  switch (a) {
    case MissionAction::Start: return "start";
    case MissionAction::Pause: return "pause";
    case MissionAction::Resume: return "resume";
    case MissionAction::Step: return "step";
    case MissionAction::Stop: return "stop";
  }
  return "?";
}

}  // namespace

MissionSession::MissionSession(db::MissionRow row, api::MissionRequest req, Executor ex, db::Store& store,
                               Metrics& metrics, SessionLimits limits)
    : id_(row.id),
      req_(std::move(req)),
      strand_(asio::make_strand(ex)),
      timer_(strand_),
      state_retry_(strand_),
      store_(store),
      metrics_(metrics),
      limits_(limits),
      row_(std::move(row)) {
  // A mission with stored ticks (loaded after a restart) shows its last one.
  if (row_.ticks > 0) {
    if (auto t = store_.tick(id_, row_.ticks - 1)) {
      const json tj = json::parse(t->json, nullptr, false);
      if (!tj.is_discarded()) {
        latest_.t = t->t;
        latest_.tick_text = t->json;
        latest_.belief = api::belief_view(tj).dump();
        latest_.tracks = api::tracks_view(tj).dump();
        latest_.plan = api::plan_view(tj).dump();
        latest_.particles = stored_samples(tj, store_.particles(id_, t->t));
      }
    }
  }
}

MissionSession::~MissionSession() = default;

json MissionSession::resource() const {
  std::lock_guard lock(m_);
  return mission_resource(row_, req_.scenario.mission.duration_steps, req_.rerun_of);
}

std::string MissionSession::state() const {
  std::lock_guard lock(m_);
  return row_.state;
}

int MissionSession::ticks() const {
  std::lock_guard lock(m_);
  return row_.ticks;
}

std::string MissionSession::view(api::MissionView v) const {
  std::lock_guard lock(m_);
  if (latest_.t < 0) {
    switch (v) {
      case api::MissionView::Belief:
        return R"({"cardinality":[],"entropy":null,"hypotheses":0,"lmb":[],"t":null})";
      case api::MissionView::Tracks: return R"({"t":null,"tracks":[]})";
      case api::MissionView::Plan: return R"({"plan":null,"t":null})";
    }
  }
  return v == api::MissionView::Belief ? latest_.belief : v == api::MissionView::Tracks ? latest_.tracks : latest_.plan;
}

std::optional<json> MissionSession::latest_particles(std::size_t max) const {
  std::lock_guard lock(m_);
  if (latest_.t < 0) return std::nullopt;
  return api::particles_json(latest_.t, api::cut_samples(latest_.particles, max));
}

// ---- state machine (on the strand) ----

void MissionSession::set_state(const std::string& to, const std::string& reason, const std::string& error) {
  std::string from;
  int last_t = -1;
  const std::int64_t at = now_ms();
  {
    std::lock_guard lock(m_);
    from = row_.state;
    row_.state = to;
    row_.updated_ms = at;
    if (!error.empty()) row_.error = error;
    last_t = row_.ticks - 1;
  }
  json ev{{"type", "state"}, {"from", from}, {"state", to}, {"reason", reason}, {"t", last_t}};
  if (!error.empty()) ev["error"] = error;
  spdlog::info("mission {}: {} -> {} ({})", id_, from, to, reason);
  broadcast_event(ev.dump());
  // A newer state supersedes one still waiting; its event is kept if it can be.
  if (!unstored_event_.empty()) (void)store_.add_event(id_, db::EventRow{0, last_t, at, "state", unstored_event_});
  unstored_event_ = ev.dump();
  state_retry_.cancel();
  store_state();
}

void MissionSession::store_state() {
  db::MissionRow row;
  {
    std::lock_guard lock(m_);
    row = row_;
  }
  std::string e = store_.update_mission_state(id_, row.state, row.updated_ms, row.error);
  if (e.empty() && !unstored_event_.empty()) {
    e = store_.add_event(id_, db::EventRow{0, row.ticks - 1, row.updated_ms, "state", unstored_event_});
    if (e.empty()) unstored_event_.clear();
  }
  if (e == db::kNoSuchMission) {  // deleted meanwhile: nothing left to store
    state_unstored_ = false;
    unstored_event_.clear();
    return;
  }
  if (e.empty()) {
    if (state_unstored_) spdlog::info("mission {}: state {} stored after all", id_, row.state);
    state_unstored_ = false;
    return;
  }
  if (!state_unstored_)
    spdlog::error("mission {}: storing state {} failed: {} (trying again every {} s)", id_, row.state, e,
                  kStateRetry.count());
  state_unstored_ = true;
  if (shutting_down_) return;
  state_retry_.expires_after(kStateRetry);
  state_retry_.async_wait(asio::bind_executor(strand_, carrying_request_id([self = shared_from_this()](const boost::system::error_code& ec) {
    if (!ec && !self->shutting_down_ && self->state_unstored_) self->store_state();
  })));
}

bool MissionSession::ensure_engine(std::string& error) {
  if (sim_ || live_) return true;
  try {
    const Mission& m = req_.scenario.mission;
    if (req_.source == MissionSource::Simulated) {
      SimulationSetup setup;
      setup.scenario = req_.scenario;
      setup.planner = req_.planner;
      setup.planner_params = req_.planner_params;
      setup.seed = req_.seed;
      if (auto e = setup.validate()) {
        error = e->field + ": " + e->reason;
        return false;
      }
      sim_ = std::make_unique<Simulation>(setup);
      agents_ = sim_->agent_models();
    } else {
      live_ = std::make_unique<MissionEngine>(m, req_.planner, req_.planner_params, req_.seed);
      agents_ = agent_models(m);
    }
    return true;
  } catch (const std::bad_alloc&) {
    spdlog::error("mission {}: the engine could not start: out of memory", id_);
    error = "the engine could not start (out of memory)";
    return false;
  } catch (const std::exception& e) {
    spdlog::error("mission {}: the engine could not start: {}", id_, e.what());
    error = "the engine could not start (internal error; the server's log has the details)";
    return false;
  }
}

bool MissionSession::engine_done() const {
  if (sim_) return sim_->done();
  return live_ && (live_->last_t() >= req_.scenario.mission.duration_steps - 1 || live_->stopped());
}

std::string MissionSession::done_reason() const {
  if (sim_ && !sim_->stop_reason().empty()) return sim_->stop_reason();
  if (live_ && live_->stopped()) return *live_->stopped();
  return "reached the mission's duration";
}

// The engine is deterministic: fed the same inputs in the same order, it gives back the same
// belief, plan and random streams. A simulated mission regenerates its scans from the seed; a
// live one is fed its stored scans. Each regenerated tick must equal the stored one byte for
// byte, or the mission is not continued (it stays interrupted, its rows untouched).
bool MissionSession::rebuild_engine(std::string& error) {
  try {
    return replay_stored(error);
  } catch (const Cancelled&) {
    error = "the server is shutting down";
  } catch (const std::bad_alloc&) {
    spdlog::error("mission {}: rebuilding the engine ran out of memory", id_);
    error = "the engine ran out of memory replaying the stored ticks";
  } catch (const std::exception& e) {
    spdlog::error("mission {}: rebuilding the engine failed: {}", id_, e.what());
    error = "the engine failed replaying the stored ticks (internal error; the server's log has the details)";
  }
  sim_.reset();
  live_.reset();
  return false;
}

bool MissionSession::replay_stored(std::string& error) {
  sim_.reset();
  live_.reset();
  if (!ensure_engine(error)) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const int n = ticks();
  const api::TickContext ctx{agents_, req_.planner_params.sample_interval};
  auto differs = [&](int t, const json& regenerated, const std::string& stored) {
    if (regenerated.dump() == stored) return false;
    error = "tick " + std::to_string(t) +
            " comes out differently from the stored one (was the mission stored by another build of the engine?)";
    return true;
  };
  auto give_up = [&] {
    sim_.reset();
    live_.reset();
    return false;
  };
  if (sim_) {
    bool ok = true;
    store_.for_each_tick(id_, 0, n - 1, [&](const db::TickRow& row) {
      if (sim_->done() || sim_->t() != row.t) {
        error = "stored tick " + std::to_string(row.t) + " does not follow the simulation's step " +
                std::to_string(sim_->t());
        return ok = false;
      }
      const StepRecord& rec = sim_->step(&stopping_);
      return ok = !differs(rec.t, api::tick_json(ctx, sim_->engine_step(), rec.scans, &rec.truth, rec.ospa2), row.json);
    });
    if (!ok) return give_up();
    if (sim_->t() != n) {
      error = "the stored ticks stop at " + std::to_string(sim_->t()) + ", not at " + std::to_string(n);
      return give_up();
    }
  } else {
    for (const auto& sr : store_.scans(id_)) {
      const json sj = json::parse(sr.json, nullptr, false);
      auto scan = sj.is_discarded() ? std::variant<TeamScan, ParamError>(ParamError{"", "is not JSON"})
                                    : api::team_scan_from_json(sj, req_.scenario.mission);
      const auto row = store_.tick(id_, sr.t);
      if (std::holds_alternative<ParamError>(scan) || !row) {
        error = "stored scan " + std::to_string(sr.t) + " cannot be read or has no tick";
        return give_up();
      }
      EngineStep out;
      if (auto e = live_->step(std::get<TeamScan>(scan), out, &stopping_)) {
        error = "stored scan " + std::to_string(sr.t) + " is refused by the engine: " + e->field + " " + e->reason;
        return give_up();
      }
      if (differs(out.t, api::tick_json(ctx, out, std::get<TeamScan>(scan), nullptr, std::nullopt), row->json))
        return give_up();
    }
  }
  spdlog::info("mission {}: engine rebuilt from {} stored ticks in {:.2f} s", id_, n,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return true;
}

void MissionSession::act(MissionAction a, std::optional<double> speed, api::JsonDone done) {
  asio::post(strand_, carrying_request_id([self = shared_from_this(), a, speed, done = std::move(done)] {
    if (self->shutting_down_) return done(ApiError{503, "the server is shutting down", ""});
    const std::string st = self->state();
    const bool live = self->req_.source == MissionSource::Live;
    auto wrong = [&](const std::string& hint) {
      done(conflict("cannot " + action_name(a) + " a mission that is " + st + hint));
    };
    // Start and resume may change the pace, once the state allows them.
    auto set_speed = [&] {
      if (!speed) return;
      {
        std::lock_guard lock(self->m_);
        self->row_.speed = *speed;
      }
      if (auto e = self->store_.update_mission_speed(self->id_, *speed, now_ms()); !e.empty())
        spdlog::error("mission {}: storing the speed failed: {}", self->id_, e);
    };
    std::string err;
    switch (a) {
      case MissionAction::Start:
        if (st != "draft")
          return wrong(st == "paused" || st == "interrupted" ? " (resume it)" : " (only a draft starts)");
        if (!self->ensure_engine(err)) {
          self->set_state("failed", "engine error", err);
          return done(ApiError{err.find("out of memory") != std::string::npos ? 503 : 500, "the mission could not start: " + err, ""});
        }
        set_speed();
        self->set_state("running", "start");
        if (!live) self->run_ticks();
        return done(self->resource());
      case MissionAction::Pause:
        if (st != "running") return wrong(" (only a running mission pauses)");
        ++self->pacing_epoch_;
        self->timer_.cancel();
        self->set_state("paused", "pause");
        return done(self->resource());
      case MissionAction::Resume: {
        if (st != "paused" && st != "interrupted") return wrong(" (only a paused or interrupted mission resumes)");
        std::string reason = "resume";
        if (st == "interrupted") {
          if (!self->rebuild_engine(err))
            return done(self->stopping_ ? ApiError{503, "the server is shutting down", ""}
                                        : conflict("cannot resume the mission: " + err));
          reason = "resumed after a restart: " + std::to_string(self->ticks()) + " stored ticks replayed";
          if (self->engine_done()) {
            self->set_state("finished", self->done_reason());
            return done(self->resource());
          }
        }
        set_speed();
        self->set_state("running", reason);
        if (!live) self->run_ticks();
        return done(self->resource());
      }
      case MissionAction::Step: {
        if (live) return done(conflict("a live mission ticks on posted scans (POST .../scans), not on step"));
        if (st != "draft" && st != "paused" && st != "interrupted")
          return wrong(st == "running" ? " (pause it first)" : " (only a draft, paused or interrupted mission steps)");
        if (st == "interrupted") {
          if (!self->rebuild_engine(err))
            return done(self->stopping_ ? ApiError{503, "the server is shutting down", ""}
                                        : conflict("cannot resume the mission: " + err));
          if (self->engine_done()) {
            const std::string why = self->done_reason();
            self->set_state("finished", why);
            return done(conflict("the mission has finished (" + why + "): nothing is left to step"));
          }
          self->set_state("paused", "step after a restart: " + std::to_string(self->ticks()) + " stored ticks replayed");
        }
        if (!self->ensure_engine(err)) {
          self->set_state("failed", "engine error", err);
          return done(ApiError{err.find("out of memory") != std::string::npos ? 503 : 500, "the mission could not start: " + err, ""});
        }
        if (st == "draft") self->set_state("paused", "step");
        const bool ok = self->tick_simulated();
        json out{{"mission", self->resource()}};
        {
          std::lock_guard lock(self->m_);
          out["tick"] = ok || self->latest_.t >= 0 ? json::parse(self->latest_.tick_text) : json();
        }
        if (!ok && self->tick_error_) return done(*self->tick_error_);
        if (!ok && self->state() == "failed")
          return done(ApiError{500, "the tick could not be stored: " + self->resource().value("error", ""), ""});
        return done(out);
      }
      case MissionAction::Stop:
        if (st != "draft" && st != "running" && st != "paused" && st != "interrupted")
          return wrong(" (it has already ended)");
        ++self->pacing_epoch_;
        self->timer_.cancel();
        self->set_state("stopped", "stop");
        self->sim_.reset();
        self->live_.reset();
        return done(self->resource());
    }
  }));
}

void MissionSession::run_ticks() {
  next_due_ = std::chrono::steady_clock::now();
  const std::uint64_t epoch = ++pacing_epoch_;
  // The ticks run under the id of the request that started or resumed them, and so does
  // every line they log.
  asio::post(strand_, carrying_request_id([self = shared_from_this(), epoch] { self->pace(epoch); }));
}

// One tick per wake-up, so that other missions on the pool and control actions on this
// strand get their turn between ticks.
void MissionSession::pace(std::uint64_t epoch) {
  if (epoch != pacing_epoch_ || shutting_down_ || state() != "running") return;
  if (!tick_simulated()) return;
  double speed;
  {
    std::lock_guard lock(m_);
    speed = row_.speed;
  }
  if (speed <= 0.0) {
    asio::post(strand_, carrying_request_id([self = shared_from_this(), epoch] { self->pace(epoch); }));
    return;
  }
  const auto period =
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / speed));
  const auto now = std::chrono::steady_clock::now();
  next_due_ += period;
  if (next_due_ < now - period) next_due_ = now;  // fell behind: do not burst
  timer_.expires_at(next_due_);
  timer_.async_wait(asio::bind_executor(strand_, carrying_request_id([self = shared_from_this(), epoch](const boost::system::error_code& ec) {
    if (!ec) self->pace(epoch);
  })));
}

MissionSession::TickEnd MissionSession::guarded_tick(int t, const std::function<void(const std::atomic<bool>*)>& work) {
  tick_error_.reset();
  {
    std::lock_guard lock(cancel_m_);
    if (stopping_) {
      tick_error_ = ApiError{503, "the server is shutting down", ""};
      return TickEnd::Shutdown;
    }
    cancel_ = false;
    deadline_hit_ = false;
  }
  const auto timeout = limits_.tick_timeout;
  const std::uint64_t armed =
      limits_.watchdog ? limits_.watchdog->arm(&cancel_, &deadline_hit_, std::chrono::steady_clock::now() + timeout) : 0;
  TickEnd end = TickEnd::Done;
  std::string error;
  try {
    work(&cancel_);
  } catch (const Cancelled&) {
    end = deadline_hit_ ? TickEnd::Deadline : TickEnd::Shutdown;
  } catch (const std::bad_alloc&) {
    spdlog::error("mission {}: tick {}: the engine ran out of memory", id_, t);
    end = TickEnd::Failed;
    error = "tick " + std::to_string(t) + ": the engine ran out of memory";
  } catch (const std::exception& e) {
    spdlog::error("mission {}: tick {}: the engine failed: {}", id_, t, e.what());
    end = TickEnd::Failed;
    error = "tick " + std::to_string(t) + ": the engine failed (internal error; the server's log has the details)";
  } catch (...) {
    spdlog::error("mission {}: tick {}: the engine failed with an exception of unknown type", id_, t);
    end = TickEnd::Failed;
    error = "tick " + std::to_string(t) + ": the engine failed (internal error; the server's log has the details)";
  }
  if (limits_.watchdog) limits_.watchdog->disarm(armed);
  if (end == TickEnd::Done) return end;
  // The engine stopped part-way through the tick: it is discarded, and nothing of the tick
  // is stored (a resume recomputes it from the stored inputs).
  sim_.reset();
  live_.reset();
  ++pacing_epoch_;
  metrics_.tick_failures.fetch_add(1);
  if (end == TickEnd::Shutdown) {
    spdlog::info("mission {}: tick {} cancelled by the shutdown (not stored; resume recomputes it)", id_, t);
    tick_error_ = ApiError{503, "the server is shutting down: tick " + std::to_string(t) +
                                    " was cancelled and not stored (resume the mission after the restart)",
                           ""};
    return end;
  }
  if (end == TickEnd::Deadline) {
    char secs[32];
    std::snprintf(secs, sizeof secs, "%g", std::chrono::duration<double>(timeout).count());
    error = "tick " + std::to_string(t) + " did not finish within the tick deadline of " + secs +
            " s (--tick-timeout): a cheaper definition (fewer particles, headings or sample points) fits it";
    spdlog::warn("mission {}: {}", id_, error);
    set_state("failed", "tick deadline", error);
    tick_error_ = ApiError{503, error + "; the mission failed", ""};
    return end;
  }
  set_state("failed", "engine error", error);
  tick_error_ = ApiError{error.find("out of memory") != std::string::npos ? 503 : 500, error + "; the mission failed", ""};
  return end;
}

void MissionSession::cancel_ticks() {
  std::lock_guard lock(cancel_m_);
  stopping_ = true;
  cancel_ = true;
}

bool MissionSession::tick_simulated() {
  tick_error_.reset();
  if (!sim_ || sim_->done()) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const int t = sim_->t();
  const StepRecord* done = nullptr;
  if (guarded_tick(t, [&](const std::atomic<bool>* cancel) { done = &sim_->step(cancel); }) != TickEnd::Done)
    return false;
  const StepRecord& rec = *done;
  metrics_.engine_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (!publish(sim_->engine_step(), rec.scans, &rec.truth, rec.ospa2)) return false;
  metrics_.tick_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  finish_if_done();
  return state() == "running" || state() == "paused";
}

void MissionSession::finish_if_done() {
  if (!engine_done()) return;
  ++pacing_epoch_;
  set_state("finished", done_reason());
  sim_.reset();
  live_.reset();
}

bool MissionSession::publish(const EngineStep& step, const TeamScan& scan, const std::vector<TruthObject>* truth,
                             std::optional<double> ospa2, json* tick_out) {
  metrics_.filter_seconds.observe(step.filter_seconds);
  if (step.plan_seconds > 0) metrics_.plan_seconds.observe(step.plan_seconds);
  const api::TickContext ctx{agents_, req_.planner_params.sample_interval};
  const json tj = api::tick_json(ctx, step, scan, truth, ospa2);
  db::TickWrite w;
  w.mission_id = id_;
  w.tick.t = step.t;
  w.tick.at_ms = now_ms();
  // The row's agent columns hold the first agent's (the tick's JSON holds the team).
  w.tick.agent_x = step.agents.front().agent_m.x();
  w.tick.agent_y = step.agents.front().agent_m.y();
  w.tick.action = step.agents.front().action;
  w.tick.entropy = step.entropy;
  w.tick.ospa2 = ospa2;
  w.tick.estimates = static_cast<int>(step.estimates.size());
  w.tick.json = tj.dump();
  w.scan = db::ScanRow{scan.t, api::team_scan_to_json(scan, req_.scenario.mission).dump()};
  auto samples = api::sample_particles(step.lmb, limits_.stored_particles);
  for (const auto& s : samples) w.particles.push_back(db::ParticleRow{s.label, s.count, s.blob});

  const auto d0 = std::chrono::steady_clock::now();
  const std::string err = store_.write_tick(w);
  metrics_.db_write_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count());
  if (!err.empty()) {
    metrics_.tick_failures.fetch_add(1);
    spdlog::error("mission {}: tick {} could not be stored: {}", id_, step.t, err);
    ++pacing_epoch_;
    set_state("failed", "database write failed", "tick " + std::to_string(step.t) + " could not be stored: " + err);
    sim_.reset();
    live_.reset();
    return false;
  }
  metrics_.ticks.fetch_add(1);

  std::lock_guard lock(m_);
  row_.ticks = step.t + 1;
  row_.updated_ms = w.tick.at_ms;
  latest_.t = step.t;
  latest_.tick_text = std::move(w.tick.json);
  latest_.belief = api::belief_view(tj).dump();
  latest_.tracks = api::tracks_view(tj).dump();
  latest_.plan = api::plan_view(tj).dump();
  latest_.particles = std::move(samples);
  // Sends only queue, so doing them under the lock keeps every client's frames in order.
  std::vector<std::pair<std::size_t, std::string>> frames;  // particle frame per distinct cap
  auto frame_for = [&](std::size_t cap) -> const std::string& {
    for (const auto& [c, f] : frames)
      if (c == cap) return f;
    frames.emplace_back(cap, api::particles_json(latest_.t, api::cut_samples(latest_.particles, cap)).dump());
    return frames.back().second;
  };
  std::erase_if(subs_, [](const Subscriber& s) { return !s.conn->is_open(); });
  for (const auto& s : subs_) {
    s.conn->send_frame(0, latest_.tick_text);
    if (s.particles > 0) s.conn->send_frame(1, frame_for(s.particles));
  }
  if (limits_.on_tick) limits_.on_tick(id_, req_, tj);
  if (tick_out) *tick_out = tj;
  return true;
}

void MissionSession::broadcast_event(const std::string& text) {
  std::lock_guard lock(m_);
  for (const auto& s : subs_) s.conn->send_event(text);
}

void MissionSession::post_scan(const json& body, api::JsonDone done) {
  asio::post(strand_, carrying_request_id([self = shared_from_this(), body, done = std::move(done)] {
    if (self->shutting_down_) return done(ApiError{503, "the server is shutting down", ""});
    // The body is checked first (a bad scan is a 422 whatever the mission's state).
    auto parsed = api::team_scan_from_json(body, self->req_.scenario.mission);
    if (auto* e = std::get_if<ParamError>(&parsed)) return done(ApiError{422, e->field + " " + e->reason, e->field});
    if (self->req_.source != MissionSource::Live)
      return done(conflict("scans are posted to live missions; this mission is simulated"));
    const TeamScan& scan = std::get<TeamScan>(parsed);
    const std::string st = self->state();
    if (st != "running") return done(conflict("the mission is " + st + ": scans are accepted while it is running"));
    std::string err;
    if (!self->ensure_engine(err)) return done(ApiError{err.find("out of memory") != std::string::npos ? 503 : 500, err, ""});
    if (scan.t <= self->live_->last_t())
      return done(ApiError{409,
                           "scan t=" + std::to_string(scan.t) + " is not after the last scan (t=" +
                               std::to_string(self->live_->last_t()) + "): old or duplicate",
                           "/t"});
    const int duration = self->req_.scenario.mission.duration_steps;
    if (scan.t >= duration)
      return done(ApiError{422, "/t must be below the mission's duration (" + std::to_string(duration) + " steps)",
                           "/t"});
    const auto t0 = std::chrono::steady_clock::now();
    EngineStep out;
    Validation invalid;
    if (self->guarded_tick(scan.t, [&](const std::atomic<bool>* cancel) { invalid = self->live_->step(scan, out, cancel); }) !=
        TickEnd::Done)
      return done(*self->tick_error_);
    if (invalid) {
      // A team of one's scan line gets the line's pointers ("/detections"), as before teams.
      const ParamError e = body.contains("scans") ? *invalid : as_scan_error(*invalid);
      return done(ApiError{422, e.field + " " + e.reason, e.field});
    }
    self->metrics_.engine_seconds.observe(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    json tick;
    if (!self->publish(out, scan, nullptr, std::nullopt, &tick))
      return done(ApiError{500, "the tick could not be stored: " + self->resource().value("error", ""), ""});
    self->metrics_.tick_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    json answer{{"tick", tick}, {"plan", api::plan_view(tick)}};
    self->finish_if_done();
    done(std::move(answer));
  }));
}

api::WsUpgrade MissionSession::stream(std::size_t particles) {
  {
    std::lock_guard lock(m_);
    std::erase_if(subs_, [](const Subscriber& s) { return !s.conn->is_open(); });
    if (subs_.size() >= limits_.clients)
      return api::problem(503, "this mission already has " + std::to_string(limits_.clients) +
                                   " stream clients (the server's limit)");
  }
  auto self = shared_from_this();
  auto slot = std::make_shared<std::weak_ptr<api::WsConnection>>();
  api::WsHandlers h;
  h.on_open = [self, slot, particles](std::shared_ptr<api::WsConnection> c) {
    *slot = c;
    const json hello{{"type", "hello"}, {"mission", self->resource()}, {"particles", particles}};
    std::lock_guard lock(self->m_);
    self->subs_.push_back(Subscriber{c, particles});
    c->send_event(hello.dump());
    if (self->latest_.t >= 0) {
      c->send_frame(0, self->latest_.tick_text);
      if (particles > 0)
        c->send_frame(1, api::particles_json(self->latest_.t, api::cut_samples(self->latest_.particles, particles)).dump());
    }
  };
  h.on_text = [slot](const std::string&) {
    if (auto c = slot->lock())
      c->send_event(R"({"type":"error","detail":"the live stream takes no commands"})");
  };
  h.on_close = [self, slot] {
    std::lock_guard lock(self->m_);
    const auto mine = slot->lock();
    std::erase_if(self->subs_, [&](const Subscriber& s) { return s.conn == mine || !s.conn->is_open(); });
  };
  return h;
}

void MissionSession::close_streams() {
  std::lock_guard lock(m_);
  for (const auto& s : subs_) {
    s.conn->send_event(R"({"type":"state","state":"deleted","reason":"the mission was deleted"})");
    s.conn->close(1000, "mission deleted");
  }
  subs_.clear();
}

void MissionSession::shutdown(std::function<void()> done) {
  asio::post(strand_, [self = shared_from_this(), done = std::move(done)] {
    self->shutting_down_ = true;
    ++self->pacing_epoch_;
    self->timer_.cancel();
    self->state_retry_.cancel();
    if (self->state_unstored_) self->store_state();  // a last try
    const std::string st = self->state();
    if (st == "running" || st == "paused") self->set_state("interrupted", "the server shut down");
    self->sim_.reset();
    self->live_.reset();
    done();
  });
}

}  // namespace unisat::server
