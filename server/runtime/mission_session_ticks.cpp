// A MissionSession's tick loop (server/runtime/mission_session.h): the pacing of a running
// simulated mission, one tick under the deadline and the shutdown's cancel flag, the tick
// stored and then published to the views and the stream's subscribers, the finish.
#include "server/runtime/mission_session.h"

#include <spdlog/spdlog.h>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <cstdio>
#include <new>

#include "api/wire/mission_json.h"
#include "engine/core/cancel.h"
#include "server/runtime/tick_watchdog.h"
#include "server/telemetry/log_format.h"

namespace unisat::server {

namespace asio = boost::asio;
using json = nlohmann::json;
using api::ApiError;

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
  w.particles = thinned_rows(thinner_, step.t, samples, w.clouds);

  const auto d0 = std::chrono::steady_clock::now();
  const std::string err = store_.write_tick(w);
  metrics_.db_write_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count());
  if (!err.empty()) {
    thinner_ = db::CloudThinner();  // what it kept of this tick is not stored
    metrics_.tick_failures.fetch_add(1);
    spdlog::error("mission {}: tick {} could not be stored: {}", id_, step.t, err);
    ++pacing_epoch_;
    set_state("failed", "database write failed", "tick " + std::to_string(step.t) + " could not be stored: " + err);
    sim_.reset();
    live_.reset();
    return false;
  }
  metrics_.ticks.fetch_add(1);
  board_.set_plans(tj);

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

}  // namespace unisat::server
