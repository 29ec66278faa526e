// What one mission costs the machine that runs it, from its definition alone, and the budget
// a server (or the CLI) holds it to before anything runs (docs/operations.md, "Budgets"):
//
//   particles   P = N sum_c n_c: the prior's labels (n_c = the largest count of cluster c
//               with rho_c(n) > 0; random clusters at their maximum) times the particles
//               per label N (filter.particles). The multi-objective baselines start empty
//               (their filter knows nothing of the prior): P = 0.
//   hypotheses  H = sum_c min(k_c, H_max): the initial belief's hypotheses (k_c = the counts
//               with rho_c(n) > 0, one factor per cluster, each capped at max_hypotheses).
//   plan work   W = candidates x sample points x n x (P + cells), an upper bound of the
//               particle (or occupancy cell) evaluations of one plan: every particle taken as
//               under each of the team's n sensors at every sample point of every candidate.
//               candidates = the sum over the agents of headings + 1 (for "unisat" plus its
//               caps of goals: min(clusters, GoalParams::max_areas) + max_track_groups; for
//               "unisat-tree" (headings + 1)(1 + beam (depth - 1)) segment rollouts), times
//               team_rounds for a team of more than one (team_planner.h); sample points =
//               floor(horizon / sample_interval) ("unisat": of its longest common horizon, the
//               flight across the workspace's diagonal plus H; the tree: of one segment);
//               cells = the occupancy grid's for the multi-objective baselines; 0 for
//               lawnmower and random.
//   tick bytes  B = the stored particle samples (12 bytes a point, min(--particles, N) points
//               per label) plus the tick message: kTickFixedBytes, kTickLabelBytes per label
//               (its LMB entry, estimate and cardinality entry), kTickPointBytes per point of
//               the candidates' paths (sample points + 2 each) and of the chosen waypoints
//               (horizon), for every agent.
//   memory      M = kBaseBytes + P kParticleBytes + sum over hypotheses (kHypothesisBytes + 4
//               tracks) + kTickCopies B: the mission's peak resident memory, calibrated on
//               this machine (tests/engine/loop/test_mission_cost.cpp measures it against a real server).
#pragma once

#include <cstddef>
#include <string>

#include "engine/core/param_error.h"
#include "engine/planning/planner.h"
#include "engine/simulation/scenario.h"

namespace unisat {

struct MissionCost {
  double labels = 0;
  double particles = 0;
  double hypotheses = 0;
  double candidates = 0;
  double sample_points = 0;
  double plan_work = 0;
  double tick_bytes = 0;
  double tick_path_bytes = 0;  ///< the part of tick_bytes that is candidate paths and waypoints
  double memory_bytes = 0;  ///< predicted peak resident memory of one such mission
};

/// The limits a definition is checked against. Defaults: docs/operations.md derives them
/// (64 missions at the budget in 24 GiB).
struct CostBudget {
  double particles = 1.0e6;
  double hypotheses = 2.5e4;
  double plan_work = 5.0e8;
  double tick_bytes = 1 << 20;

  static constexpr double kBaseBytes = 32.0 * (1 << 20);  ///< a fixed share: the server's own (8 MB idle) and more
  static constexpr double kParticleBytes = 256.0;         ///< peak bytes per prior particle
  static constexpr double kHypothesisBytes = 64.0;        ///< per hypothesis, plus 4 per track
  static constexpr double kTickCopies = 16.0;             ///< tick bytes held in memory (JSON tree, views)
  static constexpr double kTickFixedBytes = 4096.0;
  static constexpr double kTickLabelBytes = 1024.0;
  static constexpr double kTickPointBytes = 48.0;
  static constexpr double kSampleBytes = 12.0;  ///< a stored particle point: float32 x, y, w
};

/// The cost of `scenario` flown by `planner` with `params`, storing at most
/// `stored_particles` points per label per tick. The scenario must be valid.
MissionCost mission_cost(const Scenario& scenario, const std::string& planner, const PlannerParams& params,
                         std::size_t stored_particles);

/// The first figure over `budget`, with the JSON pointer of the definition's field that
/// matters most for it and a reason such as "needs 2.0e+09 particles (20000 labels x 100000
/// per label); the budget is 1.0e+06 (--max-particles)". Pointers are into the server's
/// definition (planner parameters under /planner_params).
Validation check_cost(const MissionCost& cost, const Scenario& scenario, const PlannerParams& params,
                      const CostBudget& budget);

}  // namespace unisat
