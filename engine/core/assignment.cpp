#include "engine/core/assignment.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace unisat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

namespace detail {

// Shortest augmenting path (Jonker-Volgenant 1987 / Crouse 2016): rows are inserted one at a
// time; for each, a Dijkstra search over reduced costs cost - u - v finds the cheapest
// alternating path to a free column, then duals are updated and the path is augmented.
// Only the edges leaving the inserted row can have negative reduced cost, so negative costs
// need no shifting.
bool solve_dense_with_duals(const double* cost, int rows, int cols, int* col4row, double* u,
                            double* v) {
  assert(rows >= 0 && rows <= cols);
  std::fill(u, u + rows, 0.0);
  std::fill(v, v + cols, 0.0);
  std::fill(col4row, col4row + rows, -1);
  if (rows == 0) return true;

  std::vector<double> dist(static_cast<std::size_t>(cols));
  std::vector<int> ibuf(3 * static_cast<std::size_t>(cols));
  int* const pred = ibuf.data();    // row that last relaxed column j
  int* const rem = pred + cols;     // [0, num_rem) unscanned columns, [num_rem, cols) scanned
  int* const row4col = rem + cols;  // row assigned to column j, -1 if free
  std::fill(row4col, row4col + cols, -1);

  for (int cur = 0; cur < rows; ++cur) {
    std::fill(dist.begin(), dist.end(), kInf);
    for (int j = 0; j < cols; ++j) rem[j] = j;
    int num_rem = cols;
    int i = cur;
    double min_val = 0.0;
    int sink = -1;
    while (sink < 0) {
      const double* ci = cost + static_cast<std::ptrdiff_t>(i) * cols;
      const double ui = u[i];
      double lowest = kInf;
      int best = -1;
      for (int it = 0; it < num_rem; ++it) {
        const int j = rem[it];
        const double r = min_val + ci[j] - ui - v[j];
        if (r < dist[j]) {
          dist[j] = r;
          pred[j] = i;
        }
        // Prefer free columns on ties: the search ends sooner.
        if (dist[j] < lowest || (dist[j] == lowest && row4col[j] < 0)) {
          lowest = dist[j];
          best = it;
        }
      }
      if (!(lowest < kInf)) return false;  // no finite augmenting path: infeasible
      min_val = lowest;
      const int j = rem[best];
      --num_rem;
      rem[best] = rem[num_rem];
      rem[num_rem] = j;
      if (row4col[j] < 0) {
        sink = j;
      } else {
        i = row4col[j];
      }
    }

    // Dual update over the scanned rows and columns.
    u[cur] += min_val;
    for (int it = num_rem; it < cols; ++it) {
      const int j = rem[it];
      if (j == sink) continue;
      const double delta = min_val - dist[j];
      v[j] -= delta;
      u[row4col[j]] += delta;
    }

    // Augment along the path back to `cur`.
    int j = sink;
    while (true) {
      const int p = pred[j];
      row4col[j] = p;
      const int prev = col4row[p];
      col4row[p] = j;
      if (p == cur) break;
      j = prev;
    }
  }
  return true;
}

}  // namespace detail

std::optional<Assignment> solve_assignment(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  if (rows == 0) return Assignment{};
  if (rows > cols) return std::nullopt;

  // Row-major copy: the solver scans one row at a time.
  std::vector<double> c(static_cast<std::size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double x = cost(i, j);
      assert(!std::isnan(x) && x != -kInf && "cost entries must be finite or +inf");
      c[static_cast<std::size_t>(i) * cols + j] = x;
    }
  }

  Assignment result;
  result.col_of_row.resize(static_cast<std::size_t>(rows));
  std::vector<double> duals(static_cast<std::size_t>(rows) + cols);
  if (!detail::solve_dense_with_duals(c.data(), rows, cols, result.col_of_row.data(), duals.data(),
                                      duals.data() + rows)) {
    return std::nullopt;
  }
  double total = 0.0;
  for (int i = 0; i < rows; ++i) total += cost(i, result.col_of_row[i]);
  assert(std::isfinite(total));
  result.cost = total;
  return result;
}

}  // namespace unisat
