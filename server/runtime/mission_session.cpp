// MissionSession (server/runtime/mission_session.h): its resource and the latest tick's views,
// the state machine and its stored state, the stream's subscribers, the shutdown. Its engine
// is built in mission_session_engine.cpp, its ticks run in mission_session_ticks.cpp, and its
// commands (act, post_scan) are in mission_session_commands.cpp.
#include "server/runtime/mission_session.h"

#include <spdlog/spdlog.h>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <ctime>

#include "server/telemetry/log_format.h"

namespace unisat::server {

namespace asio = boost::asio;
using json = nlohmann::json;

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
    api::ParticleSample s{r.label, 0.0, r.count, db::float_cloud(r.blob, r.count)};
    if (s.blob.empty() && r.count > 0) continue;  // not a stored cloud (blob_problem refuses those)
    for (const auto& c : tick.at("lmb"))
      if (c.at("label") == r.label) s.r = c.at("r").get<double>();
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<db::ParticleRow> thinned_rows(db::CloudThinner& thinner, int t, const std::vector<api::ParticleSample>& samples,
                                          std::vector<std::string>& clouds) {
  std::vector<db::TickCloud> now;
  now.reserve(samples.size());
  clouds.clear();
  for (const auto& s : samples) {
    now.push_back(db::TickCloud{s.label, s.count, s.blob});
    clouds.push_back(s.label);
  }
  std::vector<db::ParticleRow> rows;
  for (auto& k : thinner.keep(t, now)) rows.push_back(db::ParticleRow{std::move(k.label), k.count, std::move(k.blob)});
  return rows;
}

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
      board_(req_),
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
        board_.set_plans(tj);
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
  db::MissionRow next;
  {
    std::lock_guard lock(m_);
    next = row_;
  }
  const std::string from = next.state;
  next.state = to;
  next.updated_ms = now_ms();
  if (!error.empty()) next.error = error;
  const int last_t = next.ticks - 1;
  json ev{{"type", "state"}, {"from", from}, {"state", to}, {"reason", reason}, {"t", last_t}};
  if (!error.empty()) ev["error"] = error;
  spdlog::info("mission {}: {} -> {} ({})", id_, from, to, reason);
  // A newer state supersedes one still waiting; its event is kept if it can be.
  if (!unstored_event_.empty())
    (void)store_.add_event(id_, db::EventRow{0, last_t, next.updated_ms, "state", unstored_event_});
  unstored_event_ = ev.dump();
  state_retry_.cancel();
  // Stored first, then shown: a client that sees the new state (the resource, the stream)
  // finds its row and its event in the store (a history read or an export right after a
  // mission finished has them). A failed write shows the state all the same and tries again.
  const std::string e = write_state(next);
  {
    std::lock_guard lock(m_);
    row_.state = next.state;
    row_.updated_ms = next.updated_ms;
    row_.error = next.error;
  }
  broadcast_event(ev.dump());
  state_written(e, next.state);
}

void MissionSession::store_state() {
  db::MissionRow row;
  {
    std::lock_guard lock(m_);
    row = row_;
  }
  state_written(write_state(row), row.state);
}

std::string MissionSession::write_state(const db::MissionRow& row) {
  std::string e = store_.update_mission_state(id_, row.state, row.updated_ms, row.error);
  if (e.empty() && !unstored_event_.empty()) {
    e = store_.add_event(id_, db::EventRow{0, row.ticks - 1, row.updated_ms, "state", unstored_event_});
    if (e.empty()) unstored_event_.clear();
  }
  return e;
}

void MissionSession::state_written(const std::string& e, const std::string& state) {
  if (e == db::kNoSuchMission) {  // deleted meanwhile: nothing left to store
    state_unstored_ = false;
    unstored_event_.clear();
    return;
  }
  if (e.empty()) {
    if (state_unstored_) spdlog::info("mission {}: state {} stored after all", id_, state);
    state_unstored_ = false;
    return;
  }
  if (!state_unstored_)
    spdlog::error("mission {}: storing state {} failed: {} (trying again every {} s)", id_, state, e,
                  kStateRetry.count());
  state_unstored_ = true;
  if (shutting_down_) return;
  state_retry_.expires_after(kStateRetry);
  state_retry_.async_wait(asio::bind_executor(strand_, carrying_request_id([self = shared_from_this()](const boost::system::error_code& ec) {
    if (!ec && !self->shutting_down_ && self->state_unstored_) self->store_state();
  })));
}

void MissionSession::broadcast_event(const std::string& text) {
  std::lock_guard lock(m_);
  for (const auto& s : subs_) s.conn->send_event(text);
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
