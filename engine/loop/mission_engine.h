// One mission's estimation and planning loop, whatever the scans come from: for each scan
// the filter's joint prediction-update, the planner's observation, the estimate, and a new
// plan every replan interval. Simulation feeds it simulated scans; the server's live
// missions feed it scans posted through the API. The engine does not know which.
//
// Random streams come from the mission seed as in Simulation: the filter draws from
// Rng(seed).split(2), the planner from Rng(seed).split(3), the baselines' assessment belief
// from Rng(seed).split(6).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"
#include "engine/belief/search_areas.h"
#include "engine/planning/plan_outlook.h"
#include "engine/planning/planner.h"
#include "engine/planning/team_planner.h"

namespace unisat {

/// The filter's seed for a mission seed (`unisat filter --seed N` uses the same, so that a
/// live mission with seed N and the CLI agree on the same scans).
std::uint64_t filter_seed(std::uint64_t mission_seed);

/// One agent of the team at a step.
struct AgentStep {
  Vec2 agent_m = Vec2::Zero();  ///< its position: the scan's, or the last known (a scan's or a pose's) when it did not scan
  bool scanned = false;         ///< a scan of it was in this step
  /// The chosen candidate's action (its index among the plan's candidates): for a straight one
  /// (PlanCandidate::straight) the heading, 0 "stay"; else a path of another kind
  /// (goal-directed, a tree's sequence) that next_position follows.
  Action action = 0;
  PlanResult plan;              ///< its plan in force (fresh when replanned)
  Vec2 planned_from = Vec2::Zero();  ///< its position when the plan was made (paths start after it)
  int last_scan_t = -1;         ///< time step of its last scan, -1 before its first
  /// No scan of it in the R steps up to the plans in force, (t - R, t], R the planner
  /// parameters' replan_interval (10 by default, whatever the planner's own interval), or its
  /// link lost when they were made (TeamScan::link_lost):
  /// the team's plan did not count its path (team_planner.h), nor does the outlook; its own
  /// plan is the one it would fly were it back. Never for a team of one.
  bool silent = false;
};

/// Where agent `a` (at a.agent_m at time step t) is at t + 1 when it flies its plan in force,
/// made at `planned_at`: the chosen candidate's path point t - planned_at (a path holds the
/// positions after each step from planned_from), or, past the path's end, one more step of its
/// heading for one of the paper's straight candidates and its last point for any other path.
/// For a straight candidate this is model.step(a.agent_m, a.action) bit for bit.
Vec2 next_position(const AgentStep& a, int planned_at, int t, const AgentModel& model);

/// What one scan (or one team's scans) did to the belief and the plan.
struct EngineStep {
  int t = 0;
  std::vector<AgentStep> agents;  ///< the whole team, by agent index
  bool replanned = false;
  int planned_at = 0;    ///< time step the plans in force were made
  int plan_rounds = 0;   ///< rounds of the team's plan then (team_planner.h)
  Lmb lmb;               ///< LMB of the updated belief
  std::vector<Estimate> estimates;
  std::vector<double> cardinality;
  double entropy = 0.0;
  int hypotheses = 0;
  /// The search readout (POA, POD per prior cluster, P(all found)). For the multi-objective
  /// baselines, whose tracker knows nothing of the prior, it is read from an assessment
  /// belief: the UniSaT filter with the prior, fed the same scans (its own random stream).
  SearchStatus search;
  /// The team's plans in force's predicted effect on the readout (made when they were
  /// planned); none before the first plan or when every chosen path is empty.
  std::optional<PlanOutlook> outlook;
  /// Set when the mission's stop rule fires on this step's readout: why.
  std::optional<std::string> stop;
  /// Wall time of this step's filter update (with the estimate, cardinality and entropy) and
  /// of its plan (0 when it did not plan), in seconds: for metrics, never in the tick.
  double filter_seconds = 0.0;
  double plan_seconds = 0.0;
};

class MissionEngine {
 public:
  /// `mission` must be valid and `planner` one of planner_names(). The multi-objective
  /// baseline's tracker starts empty and grows by birth (it knows nothing of the prior).
  MissionEngine(const Mission& mission, const std::string& planner, const PlannerParams& params,
                std::uint64_t seed);

  /// Runs the filter on the team's scans (their t must be after the belief's; any subset of
  /// the team, the others keep their last known position or take their pose in `scans.poses`),
  /// then plans the whole team when t is a multiple of the replan interval (team_planner.h), an
  /// aircraft that sent no scan since the last interval began or whose link is lost
  /// (AgentStep::silent) planned but not counted on. An invalid scan changes nothing and its
  /// error is returned (field pointer into the scan JSON). `cancel` set from another thread
  /// stops the step at the filter's or the planner's next check and throws Cancelled
  /// (engine/core/cancel.h); the engine is then part-way through the step and must be
  /// discarded (a server rebuilds it from the stored inputs). Unset, it changes nothing: the
  /// same scans give the same steps bit for bit with or without a flag.
  Validation step(const TeamScan& scans, EngineStep& out, const std::atomic<bool>* cancel = nullptr);
  /// One agent's scan (a team of one's, or one member's): step(TeamScan::of(scan)), with the
  /// pointers of a single scan.
  Validation step(const Scan& scan, EngineStep& out, const std::atomic<bool>* cancel = nullptr);

  const GlmbFilter& filter() const { return *filter_; }
  const Planner& planner() const { return *planner_; }
  const Mission& mission() const { return mission_; }
  /// The stop rule's reason when it fired on the last step.
  const std::optional<std::string>& stopped() const { return stop_; }
  /// Time step of the last scan, -1 before the first.
  int last_t() const { return last_t_; }

 private:
  /// The outlook of the plans just made (plans_) from the belief `req` planned on.
  std::optional<PlanOutlook> outlook_of(const PlanRequest& req, const std::atomic<bool>* cancel) const;

  Mission mission_;
  PlannerParams params_;
  std::unique_ptr<GlmbFilter> filter_;
  std::unique_ptr<GlmbFilter> assessment_;  ///< the baselines' readout belief (null otherwise)
  std::optional<PlanOutlook> outlook_;
  std::optional<std::string> stop_;
  std::unique_ptr<Planner> planner_;
  std::vector<AgentStep> agents_;  ///< per agent: last known position, action and plan in force
  int planned_at_ = 0;
  int plan_rounds_ = 0;
  int last_t_ = -1;
};

}  // namespace unisat
