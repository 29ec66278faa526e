// Planners choose the agent's next action from the current belief (science brief
// sections 5-6). Every planner works on the same discrete action set (AgentModel), reports
// the value and the path of every candidate it considered, and can be cancelled from
// another thread (the evaluation stops at the next candidate or sample point and the
// result says so).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/models/agent_model.h"
#include "engine/planning/belief_rollout.h"
#include "engine/belief/estimator.h"
#include "engine/belief/lmb.h"
#include "engine/models/mission.h"
#include "engine/core/param_error.h"
#include "engine/core/rng.h"

namespace unisat {

/// What UniSaT's value adds up over the sample points j of a trajectory (unisat_planner.h).
enum class UnisatReward {
  Information,       ///< sum_j [h(X_j | Z_{1:j-1}) - h(X_j | Z_{1:j})]: the information of each point (eq. 8)
  PosteriorEntropy,  ///< -sum_j h(X_j | Z_{1:j}): the paper's "equivalent" form (eq. 9)
};

struct PlannerParams {
  int horizon = 40;           ///< H: look-ahead steps
  int sample_interval = 10;   ///< belief sampled (and PIMS applied) every this many steps
  int replan_interval = 10;   ///< steps flown before replanning
  int threads = 0;            ///< candidate evaluation threads; 0 = hardware concurrency
  double grid_cell_m = 20.0;  ///< occupancy grid cell of the multi-objective baseline
  double lane_spacing_m = 0;  ///< lawnmower lane spacing; 0 = 2 r_in
  /// UniSaT's value; unset, the planner's own: the posterior form for "unisat" (its long common
  /// horizon values what is found early at every later point), the information (eq. 8) for
  /// "unisat-paper" and "unisat-tree" (unisat_planner.h).
  std::optional<UnisatReward> reward;
  int team_rounds = 3;        ///< a team's plan: at most this many rounds over the agents (team_planner.h)
  int tree_depth = 3;         ///< unisat-tree: straight segments of `horizon` steps in a sequence
  int tree_beam = 3;          ///< unisat-tree: prefixes kept after each segment

  Validation validate() const;
  /// What `planner` would build over `m`'s workspace stays bounded: the multi-objective grid
  /// at most kMaxGridCells cells, the lawnmower at most kMaxLanes lanes (whose default
  /// spacing 2 r_in must then be > 0). Fields are named relative to the planner parameters.
  Validation validate_for(const std::string& planner, const Mission& m) const;

  static constexpr double kMaxGridCells = 4e6;
  static constexpr double kMaxLanes = 1e5;
};

struct PlanCandidate {
  Action action = 0;
  double value = 0.0;          ///< higher is better
  std::vector<double> objectives;  ///< planner-specific parts of the value (baseline: search, track)
  std::vector<Vec2> path;      ///< agent positions after each step over the horizon
  /// What it flies: the agent's action name ("stay", "heading 90") for the straight ones, the
  /// goal's for a goal-directed one ("north-east: orbit"; candidate_paths.h).
  std::string name;
  /// One of the agent's straight trajectories (its action is then the heading's, 0 "stay");
  /// false for a path of another kind (goal-directed, a tree's sequence).
  bool straight = true;
};

/// A path to score: a candidate before its value (candidate_paths.h).
struct PathCandidate {
  Action action = 0;
  std::string name;
  std::vector<Vec2> path;  ///< positions after each step, at least the horizon's length
  bool straight = true;    ///< PlanCandidate::straight
};

enum class PlanStatus { Ok, Cancelled };

struct PlanResult {
  PlanStatus status = PlanStatus::Ok;
  Action best = 0;
  std::vector<PlanCandidate> candidates;  ///< in action order
};

/// Another team member's chosen trajectory: its positions after each step over the horizon
/// (as PlanCandidate::path), which the planned agent's rollout sees it fly.
struct TeamPath {
  int agent = 0;                          ///< index into Mission::agents
  const std::vector<Vec2>* path = nullptr;
};

/// What a planner sees at planning time.
struct PlanRequest {
  int t = 0;
  int agent = 0;                 ///< the agent planned for (index into Mission::agents)
  Vec2 agent_m = Vec2::Zero();   ///< its position
  const Lmb* lmb = nullptr;                       ///< LMB of the filter's belief
  const std::vector<Estimate>* estimates = nullptr;  ///< the filter's estimate
  /// The other agents' chosen trajectories, ascending by agent (empty for a team of one, and
  /// for the first agent of the first round of a team's plan: team_planner.h).
  std::vector<TeamPath> team;
  /// Per agent, whether the team counts on it (false: silent, team_planner.h); null: every
  /// agent. The lawnmower splits its lanes over the counted aircraft.
  const std::vector<bool>* counted = nullptr;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  /// Steps flown between two plans.
  virtual int replan_interval() const = 0;
  /// Called after every filter update with the scan it used (planners that keep their own
  /// state, such as the baseline's occupancy grid, update it here).
  virtual void observe(const Scan& /*scan*/) {}
  virtual PlanResult plan(const PlanRequest& req, const std::atomic<bool>* cancel) = 0;
  /// Whether the plan depends on the other agents' paths (PlanRequest::team). A team plan
  /// repeats rounds only for a planner that does; the others plan each agent once.
  virtual bool cooperative() const { return true; }
};

/// Names accepted by make_planner.
inline const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names{"unisat", "unisat-paper", "unisat-tree", "multiobjective",
                                              "multiobjective-informed", "lawnmower", "random"};
  return names;
}

/// planner_names() joined by ", " (for messages).
inline std::string planner_names_text() {
  std::string s;
  for (const auto& n : planner_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// A planner by name; nullptr for an unknown name. `seed` feeds the random planner.
std::unique_ptr<Planner> make_planner(const std::string& name, const Mission& mission,
                                      const PlannerParams& params, std::uint64_t seed);

/// Runs `evaluate(k)` for k = 0..n-1 on up to `threads` threads (0 = hardware concurrency).
/// Each k is evaluated exactly once; results must not depend on scheduling.
void parallel_for(int n, int threads, const std::function<void(int)>& evaluate);

/// Index of the largest value (the smallest index on ties).
int argmax(const std::vector<PlanCandidate>& c);

/// The name of the candidate of `plan` whose action is `a` (its own name, or the agent's action
/// name for a straight one without), or agent.action_name(a) when the plan has none.
std::string action_name(const PlanResult& plan, Action a, const AgentModel& agent);

/// Per-candidate evaluation along a trajectory: called at every sample point in order, with
/// the agent position there, the steps since the previous point and since the start (the
/// index + 1 of the point in the path). Holds its own state.
using PointEvaluator = std::function<void(PlanCandidate& c, const Vec2& agent_m, int steps, int at)>;

/// Evaluates every action of `agent` along its straight trajectory from `start_m` over the
/// horizon: each candidate gets its path and a fresh evaluator from `make_evaluator`, which
/// sees the sample points every `sample_interval` steps. Candidates run on up to
/// params.threads threads; `cancel` stops the evaluation at the next sample point. The
/// caller sets the values' meaning and picks `best`.
PlanResult evaluate_trajectories(const AgentModel& agent, const PlannerParams& params, const Vec2& start_m,
                                 const std::atomic<bool>* cancel, const std::function<PointEvaluator()>& make_evaluator);
/// The same over given paths and a horizon of `horizon` steps (every path at least that long):
/// sample points every params.sample_interval steps up to the horizon, candidates in the
/// order given, on up to params.threads threads.
PlanResult evaluate_paths(std::vector<PathCandidate> paths, int horizon, const PlannerParams& params,
                          const std::atomic<bool>* cancel, const std::function<PointEvaluator()>& make_evaluator);
/// The agent's straight trajectories over `steps` steps, as paths (action order, action names).
std::vector<PathCandidate> straight_paths(const AgentModel& agent, const Vec2& start_m, int steps);

/// The agents' models of a mission, and their sensors (Mission::sensor_of), by agent index.
std::vector<AgentModel> agent_models(const Mission& mission);
std::vector<SensorModel> sensor_models(const Mission& mission);

/// The team's ideal observations at one sample point, `at` steps after planning: every agent
/// in index order at its position there, the planned one (req.agent) at `own_m`, the others
/// of req.team on their paths (held at a path's last point past its end). Returns the summed
/// entropy reduction: the team's information at the point, counted once.
double observe_team(BeliefRollout& b, const PlanRequest& req, const Vec2& own_m, int at,
                    const std::vector<SensorModel>& sensors);

/// Position of a team path `at` steps after planning (its last point past its end).
inline const Vec2& team_position(const TeamPath& p, int at) {
  return (*p.path)[static_cast<std::size_t>(std::min<int>(at, static_cast<int>(p.path->size())) - 1)];
}

/// The LMB rollout a planner starts from: the request's LMB, with the labels of its estimate
/// as the ones the PIMS detects, and the mission's models.
BeliefRollout rollout_from(const PlanRequest& req, const Mission& mission, const MotionModel& motion,
                           const SensorModel& sensor);

}  // namespace unisat
