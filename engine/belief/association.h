// Data association for the joint GLMB prediction-update (Vo, Vo and Hoang 2017).
//
// For one parent hypothesis, every row (an existing track or a birth candidate) takes one
// option: -1 (died, or not born), 0 (missed) or j+1 (detected by measurement j), with each
// measurement used by at most one row. The weight of a map gamma is the product of the
// per-row factors eta_i(gamma_i); the problem holds their logarithms.
#pragma once

#include <optional>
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
  double log_weight(const std::vector<int>& gamma) const { return log_weight(gamma.data()); }
  double log_weight(const int* gamma) const;
};

/// gamma[i] in {-1, 0, 1..meas}.
using AssociationMap = std::vector<int>;

/// Maps of one problem stored one after the other (the filter's hot path allocates nothing
/// per map).
struct AssociationMaps {
  int rows = 0;
  std::size_t count = 0;
  std::vector<int> flat;  ///< map k at [k rows, (k + 1) rows)

  const int* operator[](std::size_t k) const { return flat.data() + k * static_cast<std::size_t>(rows); }
  void reset(int r) {
    rows = r;
    count = 0;
    flat.clear();
  }
  void push(const int* gamma) {
    flat.insert(flat.end(), gamma, gamma + rows);
    ++count;
  }
  /// Sorts the maps lexicographically and removes duplicates.
  void sort_unique();
  std::vector<AssociationMap> to_vectors() const;
};

/// Distinct maps visited by a Gibbs sampler run for `samples` sweeps, started from the
/// best non-detection option of each row (Vo, Vo and Hoang 2017, Algorithm 1). Maps with
/// zero weight are never returned. The output is sorted, so it does not depend on the
/// order in which maps were visited.
std::vector<AssociationMap> gibbs_associations(const AssociationProblem& p, int samples, Rng& rng);
void gibbs_associations(const AssociationProblem& p, int samples, Rng& rng, AssociationMaps& out);

/// Every map of non-zero weight, when the rows' options with non-zero weight multiply to at
/// most `limit` (an upper bound of the number of maps); otherwise nothing. Sorted like
/// gibbs_associations' output. A parent hypothesis whose problem is this small gets all its
/// children exactly, with no random draw (a sampler would only find some of them again and
/// again).
std::optional<std::vector<AssociationMap>> all_associations(const AssociationProblem& p, double limit);
/// The same into `out`; false (and `out` untouched) when the bound exceeds `limit`.
bool all_associations(const AssociationProblem& p, double limit, AssociationMaps& out);

/// The k highest-weight maps, by Murty's ranked assignment on the cost matrix
/// [detections | missed_i on the diagonal | died_i on the diagonal], in decreasing weight.
std::vector<AssociationMap> murty_associations(const AssociationProblem& p, int k);
void murty_associations(const AssociationProblem& p, int k, AssociationMaps& out);

}  // namespace unisat
