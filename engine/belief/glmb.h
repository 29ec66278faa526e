// A generalised labelled multi-Bernoulli density (Vo and Vo 2013, eq. 2 of the paper):
//
//   pi(X) = sum_h w_h delta_{I_h}(L(X)) prod_{x in X} p^{(xi_h)}(x)
//
// stored as a table of tracks (label + density, one entry per (label, history)) and a list
// of hypotheses, each a sorted set of track indices with a log-weight. Weights are kept as
// natural logarithms and normalised with log-sum-exp.
#pragma once

#include <vector>

#include "engine/belief/track.h"

namespace unisat {

struct Hypothesis {
  std::vector<int> tracks;  ///< sorted indices into Glmb::tracks, distinct labels
  double log_w = 0.0;
};

struct Glmb {
  int t = 0;  ///< time step of the belief
  std::vector<Track> tracks;
  std::vector<Hypothesis> hyps;

  /// Pr(|X| = n) for n = 0..max hypothesis size.
  std::vector<double> cardinality() const;
  /// Normalises the hypothesis weights in place (log-sum-exp = 0); returns the log total.
  double normalise();
  /// Sum of the hypothesis weights (1 after normalise()).
  double total_weight() const;
};

}  // namespace unisat
