// A MissionSession's commands (server/runtime/mission_session.h), each run on the mission's
// strand: act (start, pause, resume, step, stop: the state machine's transitions and their
// 409s), post_scan (a live mission's scan, checked and then ticked) and post_pose (an
// aircraft's pose without a scan, for its autopilot board).
#include "server/runtime/mission_session.h"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <chrono>

#include "api/wire/mission_json.h"
#include "server/telemetry/log_format.h"

namespace unisat::server {

namespace asio = boost::asio;
using json = nlohmann::json;
using api::ApiError;
using api::MissionAction;
using api::MissionSource;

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

void MissionSession::post_scan(const json& body, api::JsonDone done) {
  asio::post(strand_, carrying_request_id([self = shared_from_this(), body, done = std::move(done)] {
    if (self->shutting_down_) return done(ApiError{503, "the server is shutting down", ""});
    // The body is checked first (a bad scan is a 422 whatever the mission's state).
    auto parsed = api::team_scan_from_json(body, self->req_.scenario.mission);
    if (auto* e = std::get_if<ParamError>(&parsed)) return done(ApiError{422, e->field + " " + e->reason, e->field});
    if (self->req_.source != MissionSource::Live)
      return done(conflict("scans are posted to live missions; this mission is simulated"));
    TeamScan scan = std::get<TeamScan>(std::move(parsed));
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
    // A team's aircraft that did not scan take their autopilot's pose, and lost links make
    // their aircraft silent (autopilot_board.h); stored with the scans, so resume sees them.
    self->board_.complete(scan, now_ms());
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
    self->board_.used(scan);
    self->metrics_.tick_seconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    json answer{{"tick", tick}, {"plan", api::plan_view(tick)}};
    self->finish_if_done();
    done(std::move(answer));
  }));
}

api::JsonResult MissionSession::post_pose(const json& body) {
  auto parsed = api::pose_from_json(body, req_.scenario.mission, req_.origin);
  if (auto* e = std::get_if<ParamError>(&parsed)) {
    if (e->field == "/position" && !req_.origin) return ApiError{409, e->field + " " + e->reason, e->field};
    return ApiError{422, e->field + " " + e->reason, e->field.empty() ? "/" : e->field};
  }
  if (req_.source != MissionSource::Live) return conflict("poses are posted to live missions; this mission is simulated");
  const std::string st = state();
  if (st != "running" && st != "paused")
    return conflict("the mission is " + st + ": poses are accepted while it is running or paused");
  const api::PoseReport& p = std::get<api::PoseReport>(parsed);
  board_.pose(p, now_ms());
  json answer{{"agent", req_.scenario.mission.agents[static_cast<std::size_t>(p.agent)].name},
              {"pose", {{"x", p.pose_m.x()}, {"y", p.pose_m.y()}}}};
  return answer;
}

}  // namespace unisat::server
