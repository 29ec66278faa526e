// A simulation scenario: the prior the planner is given (a mission) and the true clusters
// the ground truth is drawn from, which may differ (science brief sections 7-8). The
// "random" scenario draws its clusters per run instead (the paper's Random case).
#pragma once

#include <optional>
#include <string>

#include "engine/models/mission.h"
#include "engine/core/rng.h"

namespace unisat {

/// The paper's random environment: 1..6 Gaussian clusters placed uniformly with a buffer
/// from the edge, per-axis standard deviations uniform in [min_sigma, max_sigma], a
/// correlation coefficient uniform in [-max_correlation, max_correlation], and a random
/// cardinality pmf on 0..max_cardinality (entries uniform in [0, 1], normalised). The prior
/// equals the truth. The paper samples sigma in [0, 64] and correlation in [-1, 1]; we keep
/// sigma >= 1 m and |correlation| <= 0.95 so that every covariance is positive definite.
struct RandomClusters {
  int min_clusters = 1;
  int max_clusters = 6;
  double buffer_m = 100.0;
  double min_sigma_m = 1.0;
  double max_sigma_m = 64.0;
  double max_correlation = 0.95;
  int max_cardinality = 3;

  Validation validate(const Workspace& ws) const;
  PopulationPrior draw(const Workspace& ws, Rng& rng) const;
};

/// A scenario is a world and the model the filter and the planner are told of it. The world and
/// the model agree (science brief section 2): the true objects move by the mission's motion and
/// each lasts a step with the mission's survival P_S (`Mission::survival`, that of found
/// objects), so a world with P_S < 1 loses objects as the filter expects. A scenario may state
/// a mismatch on purpose: `truth_motion` and `truth_survival` are then the world's, and the
/// mission's motion and survival only what the filter is told. The true clusters are the
/// mission's prior unless `truth` says otherwise (the paper's Overestimate and Underestimate).
struct Scenario {
  std::string name;
  Mission mission;          ///< the prior given to the filter and the planner
  PopulationPrior truth;    ///< the true clusters (equal to mission.prior unless stated)
  bool random_start = true; ///< the agent starts at a uniform random point of the workspace
  std::optional<RandomClusters> random_clusters;
  std::optional<MotionParams> truth_motion;  ///< the world's motion where it differs from the model's
  std::optional<double> truth_survival;      ///< the world's P_S per step where it differs

  /// How the true objects move: truth_motion, else the mission's.
  const MotionParams& world_motion() const { return truth_motion ? *truth_motion : mission.motion; }
  /// Probability that a true object lasts one step: truth_survival, else Mission::survival.
  double world_survival() const { return truth_survival ? *truth_survival : mission.survival; }
  /// Whether the world differs from what the filter is told (a stated mismatch).
  bool mismatched_world() const;

  Validation validate() const;
};

/// The scenario flown by a team of `n` >= 1 agents: the first agent of `s` and n - 1 copies of
/// it (same start, speed, headings and sensor), named "uav1".."uav<n>" (a team of one keeps
/// its agent as it is). Its name gets "/<n> agents" for n > 1.
Scenario with_team(Scenario s, int n);

}  // namespace unisat
