#include "engine/simulation/ospa.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "engine/core/assignment.h"

namespace unisat {

Ospa ospa(const std::vector<Vec2>& truth, const std::vector<Vec2>& est, double c_m, double p) {
  assert(c_m > 0.0 && p >= 1.0);
  const bool truth_rows = truth.size() <= est.size();
  const std::vector<Vec2>& rows = truth_rows ? truth : est;
  const std::vector<Vec2>& cols = truth_rows ? est : truth;
  const auto m = static_cast<Eigen::Index>(rows.size());
  const auto n = static_cast<Eigen::Index>(cols.size());
  Ospa out;
  if (n == 0) return out;
  auto power = [](double x, double q) { return q == 1.0 ? x : std::pow(x, q); };
  // Costs (d_c / c)^p in [0, 1].
  double loc = 0.0;
  if (m > 0) {
    Eigen::MatrixXd cost(m, n);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        cost(i, j) = power(
            std::min(
                c_m,
                (rows[static_cast<std::size_t>(i)] - cols[static_cast<std::size_t>(j)]).norm()) /
                c_m,
            p);
    const auto a = solve_assignment(cost);
    assert(a.has_value());
    for (Eigen::Index i = 0; i < m; ++i) loc += cost(i, a->col_of_row[static_cast<std::size_t>(i)]);
  }
  const double nn = static_cast<double>(n);
  const double card = static_cast<double>(n - m);
  out.distance = c_m * power((loc + card) / nn, 1.0 / p);
  out.localisation = c_m * power(loc / nn, 1.0 / p);
  out.cardinality = c_m * power(card / nn, 1.0 / p);
  return out;
}

}  // namespace unisat
