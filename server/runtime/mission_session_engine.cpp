// A MissionSession's engine (server/runtime/mission_session.h): built from the definition (a
// Simulation or a live MissionEngine), rebuilt after a restart by replaying the stored inputs
// (and checking them against the stored ticks), and when it is done.
#include "server/runtime/mission_session.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <new>

#include "api/wire/mission_json.h"
#include "engine/core/cancel.h"

namespace unisat::server {

using json = nlohmann::json;
using api::MissionSource;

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
    const std::string text = regenerated.dump();
    if (text == stored) return false;
    // A message an earlier build stored (issue 33 left points out of candidates' paths).
    const json old = json::parse(stored, nullptr, false);
    if (!old.is_discarded() && api::tick_in_current_form(old).dump() == text) return false;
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

}  // namespace unisat::server
