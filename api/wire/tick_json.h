// Wire format of a mission's ticks: the message the WebSocket stream sends per tick, which is
// also what the database stores and what /tracks, /belief and /plan slice, and the particle
// frames. Nothing here reads a clock: the same seed gives the same messages byte for byte.
//
// Tick message:
//   {"type": "tick", "t", "agent": {"x", "y"}, "action", "action_name",
//    "replanned", "plan": <plan>, "detections": [[x, y], ...], "estimates": [<estimate>],
//    "lmb": [<component>], "cardinality": [p0, ...], "entropy", "hypotheses",
//    "truth"?: [{"id", "x", "y"}], "ospa2"?}              (truth and ospa2 when simulated)
//   A team of more than one agent: "agent", "action", "action_name" and "plan" are the first
//   agent's (its plan's "outlook" the team's), "detections" every scan's in the team's order,
//   and the tick adds "agents": [{"name", "agent": {"x", "y"}, "scanned" (a scan of it was in
//   this tick; otherwise its last known position), "silent" (no scan of it in the replanning
//   interval up to the plans in force: the team's plan does not count on it; mission_engine.h),
//   "action", "action_name", "plan": <plan>
//   without "outlook" | null, "detections": its own}] and "plan_rounds" (team_planner.h). A
//   team of one's tick is what it was before teams.
// Plan: {"planned_at", "from": [x, y], "best", "action_name", "waypoints": [[x, y], ...]
//        (the chosen trajectory, one point per step after "from"), "candidates": [{"action",
//        "action_name", "value", "objectives"?, "path": [[x, y], ...] ("from", then the
//        trajectory at its sample points and its end, less the points its line does not need:
//        one equal to the point before, or on the straight segment between its neighbours)}]}
// Particle frame: {"type": "particles", "t", "labels": [{"label", "r",
//   "points": [[x, y, w], ...]}]} with at most `max` points per label.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/models/agent_model.h"
#include "engine/simulation/ground_truth.h"
#include "engine/loop/mission_engine.h"

namespace unisat::api {

struct TickContext {
  const std::vector<AgentModel>& agents;  ///< the team, by agent index
  int sample_interval = 10;  ///< the planner's: candidate paths are sent at these points
};

nlohmann::json tick_json(const TickContext& ctx, const EngineStep& step, const TeamScan& scans,
                         const std::vector<TruthObject>* truth, std::optional<double> ospa2);

/// One label's downsampled cloud: float32 x, y, w triples, little-endian (the database's
/// blob format), weights normalised to sum 1.
struct ParticleSample {
  std::string label;
  double r = 0.0;
  int count = 0;
  std::string blob;
};

/// The SMC components' clouds, each cut to at most `max` points: all of them when the cloud
/// is small enough, otherwise a systematic resample with a fixed offset (no random draw), each
/// point then weighing 1/max. GM components have no cloud and are left out.
std::vector<ParticleSample> sample_particles(const Lmb& lmb, std::size_t max);
/// The same cut applied to a stored sample (a sample already within `max` comes back as it is).
ParticleSample cut_sample(const ParticleSample& s, std::size_t max);
std::vector<ParticleSample> cut_samples(const std::vector<ParticleSample>& s, std::size_t max);
nlohmann::json particles_json(int t, const std::vector<ParticleSample>& labels);

/// The views of a tick message: {"t", "cardinality", "entropy", "hypotheses", "lmb"},
/// {"t", "tracks": estimates}, {"t", "agent", "action", "action_name", "plan", "agents"? (a team)}.
nlohmann::json belief_view(const nlohmann::json& tick);
nlohmann::json tracks_view(const nlohmann::json& tick);
nlohmann::json plan_view(const nlohmann::json& tick);

/// A tick message stored by a build before issue 33 in this build's form: every candidate's
/// path (the plan's and each aircraft's) without the points its line does not need, as
/// tick_json leaves them out. A message already in this form comes back unchanged. Resume
/// compares the messages it regenerates with the stored ones in this form.
nlohmann::json tick_in_current_form(nlohmann::json tick);

}  // namespace unisat::api
