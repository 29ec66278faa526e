// Data association for the joint GLMB prediction-update (Vo, Vo and Hoang 2017).
//
// For one parent hypothesis, every row (an existing track or a birth candidate) takes one
// option: -1 (died, or not born), 0 (missed) or j+1 (detected by measurement j), with each
// measurement used by at most one row. The weight of a map gamma is the product of the
// per-row factors eta_i(gamma_i); the problem holds their logarithms.
#pragma once

#include <vector>

#include "engine/core/rng.h"

namespace unisat {

struct AssociationProblem {
  int rows = 0;
  int meas = 0;
  /// rows x (2 + meas), row-major: column 0 = died, 1 = missed, 2 + j = detected by z_j.
  std::vector<double> log_eta;

  int cols() const { return 2 + meas; }
  double at(int row, int col) const { return log_eta[static_cast<std::size_t>(row * cols() + col)]; }
  double& at(int row, int col) { return log_eta[static_cast<std::size_t>(row * cols() + col)]; }
  /// log prod_i eta_i(gamma_i).
  double log_weight(const std::vector<int>& gamma) const;
};

/// gamma[i] in {-1, 0, 1..meas}.
using AssociationMap = std::vector<int>;

/// Distinct maps visited by a Gibbs sampler run for `samples` sweeps, started from the
/// best non-detection option of each row (Vo, Vo and Hoang 2017, Algorithm 1). Maps with
/// zero weight are never returned. The output is sorted, so it does not depend on the
/// order in which maps were visited.
std::vector<AssociationMap> gibbs_associations(const AssociationProblem& p, int samples, Rng& rng);

/// The k highest-weight maps, by Murty's ranked assignment on the cost matrix
/// [detections | missed_i on the diagonal | died_i on the diagonal], in decreasing weight.
std::vector<AssociationMap> murty_associations(const AssociationProblem& p, int k);

}  // namespace unisat
