#include "server/runtime/replay_session.h"

#include <spdlog/spdlog.h>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <algorithm>
#include <climits>
#include <cmath>

#include "api/wire/tick_json.h"
#include "server/runtime/mission_session.h"
#include "server/telemetry/log_format.h"

namespace unisat::server {

namespace asio = boost::asio;
using json = nlohmann::json;

namespace {

/// The tick at mission time `s` (seconds), clamped to what an int holds.
int tick_at(double s, double dt) {
  const double t = std::floor(s / dt + 1e-9);
  return t >= static_cast<double>(INT32_MAX) ? INT32_MAX : static_cast<int>(std::max(0.0, t));
}

}  // namespace

json stored_particle_frame(const db::Store& store, const std::string& mission_id, const db::TickRow& tick,
                           std::size_t max) {
  const json tj = json::parse(tick.json);
  return api::particles_json(tick.t, api::cut_samples(stored_samples(tj, store.particles(mission_id, tick.t)), max));
}

ReplaySession::ReplaySession(ReplaySetup setup, const db::Store& store, Executor ex)
    : setup_(std::move(setup)),
      store_(store),
      strand_(asio::make_strand(ex)),
      timer_(strand_),
      speed_(setup_.query.speed),
      reverse_(setup_.query.reverse) {}

api::WsHandlers ReplaySession::handlers() {
  api::WsHandlers h;
  auto self = shared_from_this();
  h.on_open = [self](std::shared_ptr<api::WsConnection> c) {
    asio::post(self->strand_, carrying_request_id([self, c] { self->open(c); }));
  };
  h.on_text = [self](const std::string& text) {
    asio::post(self->strand_, carrying_request_id([self, text] { self->command(text); }));
  };
  h.on_close = [self] {
    asio::post(self->strand_, [self] {
      self->stop_timer();
      self->conn_.reset();  // breaks the cycle socket -> handlers -> session -> socket
    });
  };
  return h;
}

void ReplaySession::shutdown() {
  asio::post(strand_, [self = shared_from_this()] {
    self->shut_down_ = true;
    self->stop_timer();
    if (self->conn_) self->conn_->close(1001, "the server is shutting down");
    self->conn_.reset();
  });
}

void ReplaySession::open(std::shared_ptr<api::WsConnection> c) {
  if (shut_down_) return c->close(1001, "the server is shutting down");
  conn_ = std::move(c);
  const auto& q = setup_.query;
  int target = reverse_ ? INT32_MAX : 0;
  if (q.from) target = *q.from;
  if (q.at) target = tick_at(*q.at, setup_.dt);
  if (!seek(target)) state_ = State::Ended;
  if (state_ == State::Playing) schedule();
  status();
}

bool ReplaySession::seek(int target) {
  auto row = store_.next_tick(setup_.mission_id, target, !reverse_);
  if (!row) row = store_.next_tick(setup_.mission_id, target, reverse_);  // past an end: the end itself
  if (!row) return false;
  emit(*row);
  return true;
}

void ReplaySession::emit(const db::TickRow& row) {
  if (!conn_) return;
  cur_ = row.t;
  conn_->send_frame(0, row.json);
  if (setup_.query.particles > 0) {
    try {
      conn_->send_frame(1, stored_particle_frame(store_, setup_.mission_id, row, setup_.query.particles).dump());
    } catch (const std::exception& e) {  // a stored tick is ours; this is a broken file
      spdlog::error("replay of {}: tick {} cannot be read: {}", setup_.mission_id, row.t, e.what());
    }
  }
}

void ReplaySession::stop_timer() {
  ++epoch_;
  next_.reset();
  timer_.cancel();
}

void ReplaySession::schedule() {
  stop_timer();
  if (!conn_ || state_ != State::Playing) return;
  // Asked before looking for the next tick: a mission that stops running has stored its last
  // tick before, so the look that follows sees it.
  const bool ticking = !reverse_ && setup_.still_ticking && setup_.still_ticking();
  const int from = reverse_ ? cur_ - 1 : cur_ + 1;
  std::optional<db::TickRow> row;
  if (from >= 0) row = store_.next_tick(setup_.mission_id, from, !reverse_);
  double wait_s = 0.0;
  if (row) {
    wait_s = std::abs(row->t - cur_) * setup_.dt / speed_;
    next_ = std::move(row);
  } else if (ticking) {
    wait_s = std::min(setup_.dt / speed_, 0.25);  // the mission's next tick is not stored yet
  } else {
    state_ = State::Ended;  // the caller reports it
    return;
  }
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(wait_s)));
  timer_.async_wait(asio::bind_executor(
      strand_, carrying_request_id([self = shared_from_this(), epoch = epoch_](const boost::system::error_code& ec) {
        if (!ec) self->on_timer(epoch);
      })));
}

void ReplaySession::on_timer(std::uint64_t epoch) {
  if (epoch != epoch_ || !conn_ || state_ != State::Playing) return;
  if (next_) emit(*next_);
  schedule();
  if (state_ == State::Ended) status();
}

void ReplaySession::command(const std::string& text) {
  if (!conn_) return;
  auto parsed = api::parse_replay_command(text);
  if (const auto* e = std::get_if<ParamError>(&parsed)) {
    const std::string detail = e->field.empty() ? "the command " + e->reason : e->field + " " + e->reason;
    conn_->send_event(json{{"type", "error"}, {"field", e->field}, {"detail", detail}}.dump());
    return;
  }
  const auto& c = std::get<api::ReplayCommand>(parsed);
  using Kind = api::ReplayCommand::Kind;
  switch (c.kind) {
    case Kind::Pause:
      stop_timer();
      if (state_ == State::Playing) state_ = State::Paused;
      break;
    case Kind::Resume:
      if (state_ == State::Ended) {  // from the start again
        if (!seek(reverse_ ? INT32_MAX : 0)) break;
      }
      state_ = State::Playing;
      schedule();
      break;
    case Kind::Seek: {
      const int target = c.tick ? *c.tick : tick_at(*c.time, setup_.dt);
      stop_timer();
      if (!seek(target)) {
        state_ = State::Ended;
        break;
      }
      if (state_ == State::Ended) state_ = State::Paused;
      if (state_ == State::Playing) schedule();
      break;
    }
    case Kind::Speed:
      speed_ = c.speed;
      if (state_ == State::Playing) schedule();
      break;
    case Kind::Direction:
      reverse_ = c.reverse;
      if (state_ == State::Ended) state_ = State::Paused;
      if (state_ == State::Playing) schedule();
      break;
  }
  status();
}

void ReplaySession::status() {
  if (!conn_) return;
  const char* st = state_ == State::Playing ? "playing" : state_ == State::Paused ? "paused" : "ended";
  const auto range = store_.tick_range(setup_.mission_id);
  json j{{"type", "replay"},
         {"state", st},
         {"t", cur_ >= 0 ? json(cur_) : json()},
         {"time", cur_ >= 0 ? json(cur_ * setup_.dt) : json()},
         {"speed", speed_},
         {"direction", reverse_ ? "reverse" : "forward"},
         {"first", range ? json(range->first) : json()},
         {"last", range ? json(range->second) : json()}};
  conn_->send_event(j.dump());
}

}  // namespace unisat::server
