#pragma once
// Murty's ranked assignment: the k best solutions of a rectangular assignment problem.
//
// Why: a GLMB filter update keeps, for each prior hypothesis, only the k most likely
// measurement-to-track associations; with costs = negative log-likelihoods these are exactly
// the k lowest-cost assignments of the (tracks x [measurements | misses | deaths]) matrix.
//
// Method: K. G. Murty, "An algorithm for ranking all the assignments in order of increasing
// cost", Operations Research 16(3):682-687, 1968. Each solved node's solution space is
// partitioned into disjoint subproblems (rows 0..t-1 forced to their columns, row t forbidden
// from its column); the subproblems are kept in a priority queue by optimal cost. Each
// subproblem is re-solved from its parent's optimal solution and dual variables by a single
// shortest augmenting path (the warm start of Miller, Stone & Cox, "Optimizing Murty's ranked
// assignment method", IEEE TAES 33(3), 1997, with the rectangular problem implicitly padded to
// square by zero-cost dummy rows), so each subproblem costs O(rows * cols) instead of a full
// O(rows^2 * cols) solve (engine/assignment.h; Jonker & Volgenant 1987, Crouse 2016).
// Queued subproblems store only their cost; the (at most k) popped ones are recomputed from
// their parent, so memory is O(k * rows) small records plus O(k * (rows + cols)) doubles.

#include <Eigen/Dense>
#include <vector>

#include "engine/core/assignment.h"

namespace unisat {

/// Murty (1968) ranked assignment: the k lowest-cost assignments in non-decreasing cost
/// order (fewer if fewer feasible assignments exist). Ties are broken deterministically
/// (same input, same output order, always).
/// Same conventions as solve_assignment: +inf entries are forbidden, costs may be negative,
/// rows > cols or no finite assignment gives an empty vector, k <= 0 gives an empty vector,
/// zero rows gives one empty assignment with cost 0. The returned assignments are distinct.
std::vector<Assignment> murty_k_best(const Eigen::MatrixXd& cost, int k);

}  // namespace unisat
