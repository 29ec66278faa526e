// OSPA: the per-step distance between a set of true positions and a set of estimated ones
// (Schuhmacher, Vo and Vo 2008), the metric the GLMB papers and their demos report each scan
// (OSPA(2), ospa2.h, is its form over track histories in a time window).
//
// With X = {x_1..x_m}, Y = {y_1..y_n}, m <= n (swapped otherwise), cut-off c and order p,
//
//   d_c(x, y) = min(c, ||x - y||),
//   OSPA(X, Y) = ( (1/n) ( min_pi sum_{i=1..m} d_c(x_i, y_pi(i))^p + c^p (n - m) ) )^(1/p),
//   OSPA = 0 when m = n = 0,
//
// and its two parts, which sum to OSPA^p:
//
//   localisation^p = (1/n) min_pi sum d_c(x_i, y_pi(i))^p,   cardinality^p = (1/n) c^p (n - m).
//
// The assignment pi is solved exactly (engine/core/assignment.h). Evaluated as
// c ((1/n) (min_pi sum (d_c/c)^p + (n - m)))^(1/p) so that c^p cannot overflow.
//
// Reference: D. Schuhmacher, B.-T. Vo, B.-N. Vo, "A consistent metric for performance
// evaluation of multi-object filters", IEEE Trans. Signal Processing 56(8):3447-3457, 2008.
#pragma once

#include <vector>

#include "engine/core/state.h"

namespace unisat {

struct Ospa {
  double distance = 0.0;      ///< OSPA(X, Y), in [0, c]
  double localisation = 0.0;  ///< its localisation part
  double cardinality = 0.0;   ///< its cardinality part
};

/// OSPA of cut-off c_m (metres, > 0) and order p (>= 1) between two sets of positions.
Ospa ospa(const std::vector<Vec2>& truth, const std::vector<Vec2>& est, double c_m, double p);

}  // namespace unisat
