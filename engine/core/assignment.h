#pragma once
// Optimal rectangular linear assignment (rows <= cols) by shortest augmenting paths.
//
// Why: the GLMB update ranks data-association hypotheses by solving many small assignment
// problems (about 30 rows x 70 columns, thousands of times per second), both directly and
// inside Murty's ranked assignment (engine/murty.h). A dense shortest-augmenting-path solver
// with dual variables is O(rows^2 * cols), allocation-light, handles forbidden (+inf) entries
// and negative costs natively, and its duals allow the warm starts Murty's algorithm needs.
//
// References:
//   R. Jonker, A. Volgenant, "A shortest augmenting path algorithm for dense and sparse linear
//   assignment problems", Computing 38(4):325-340, 1987.
//   D. F. Crouse, "On implementing 2D rectangular assignment algorithms", IEEE Transactions on
//   Aerospace and Electronic Systems 52(4):1679-1696, 2016 (the rectangular variant used here).

#include <Eigen/Dense>
#include <optional>
#include <vector>

namespace unisat {

/// One assignment of rows to distinct columns. col_of_row[i] is the column given to row i.
struct Assignment {
  std::vector<int> col_of_row;
  double cost = 0.0;  // sum of cost(i, col_of_row[i])
};

/// Minimum-cost assignment of every row to a distinct column (rows <= cols).
/// Entries equal to +infinity are forbidden. Returns std::nullopt when no assignment
/// with finite cost exists (or rows > cols). Costs may be negative.
/// Precondition (asserted): no entry is NaN or -infinity.
/// Zero rows yields one empty assignment with cost 0.
std::optional<Assignment> solve_assignment(const Eigen::MatrixXd& cost);

namespace detail {

/// Core of solve_assignment, shared with murty.cpp (not part of the public interface).
/// `cost` is a dense row-major rows x cols matrix, 0 <= rows <= cols, +inf = forbidden.
/// On success (returns true) fills col4row[rows], u[rows], v[cols] with an optimal assignment
/// and dual variables satisfying
///   cost(i,j) - u[i] - v[j] >= 0 for all finite entries, == 0 on assigned pairs,
///   v[j] == 0 on unassigned columns and v[j] <= 0 on assigned columns.
/// Returns false when no finite-cost assignment exists (outputs are then unspecified).
bool solve_dense_with_duals(const double* cost, int rows, int cols, int* col4row, double* u,
                            double* v);

}  // namespace detail
}  // namespace unisat
