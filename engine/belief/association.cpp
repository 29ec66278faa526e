#include "engine/belief/association.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <set>

#include "engine/core/log_math.h"
#include "engine/belief/murty.h"

namespace unisat {

double AssociationProblem::log_weight(const std::vector<int>& gamma) const {
  double s = 0.0;
  for (int i = 0; i < rows; ++i) s += at(i, gamma[static_cast<std::size_t>(i)] + 1);
  return s;
}

std::vector<AssociationMap> gibbs_associations(const AssociationProblem& p, int samples, Rng& rng) {
  const int n = p.rows, m = p.meas, nc = p.cols();
  AssociationMap gamma(static_cast<std::size_t>(n));
  std::vector<int> used_by(static_cast<std::size_t>(m), -1);
  for (int i = 0; i < n; ++i) gamma[static_cast<std::size_t>(i)] = p.at(i, 1) >= p.at(i, 0) ? 0 : -1;
  std::set<AssociationMap> seen;
  if (p.log_weight(gamma) > kNegInf) seen.insert(gamma);

  std::vector<double> prob(static_cast<std::size_t>(nc));
  for (int s = 1; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      int& gi = gamma[static_cast<std::size_t>(i)];
      if (gi > 0) used_by[static_cast<std::size_t>(gi - 1)] = -1;
      double mx = kNegInf;
      for (int c = 0; c < nc; ++c) {
        const bool free = c < 2 || used_by[static_cast<std::size_t>(c - 2)] < 0;
        const double v = free ? p.at(i, c) : kNegInf;
        prob[static_cast<std::size_t>(c)] = v;
        mx = std::max(mx, v);
      }
      if (mx == kNegInf) return {seen.begin(), seen.end()};  // no feasible option (P_D = 1 cases)
      double total = 0.0;
      for (double& v : prob) total += (v = v == kNegInf ? 0.0 : std::exp(v - mx));
      double u = rng.uniform() * total;
      int pick = nc - 1;
      for (int c = 0; c < nc; ++c) {
        if (u < prob[static_cast<std::size_t>(c)]) {
          pick = c;
          break;
        }
        u -= prob[static_cast<std::size_t>(c)];
      }
      while (prob[static_cast<std::size_t>(pick)] == 0.0) --pick;  // rounding at the end
      gi = pick - 1;
      if (gi > 0) used_by[static_cast<std::size_t>(gi - 1)] = i;
    }
    seen.insert(gamma);
  }
  return {seen.begin(), seen.end()};
}

std::vector<AssociationMap> murty_associations(const AssociationProblem& p, int k) {
  const int n = p.rows, m = p.meas;
  if (n == 0) return {AssociationMap{}};
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(n, m + 2 * n, inf);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) cost(i, j) = -p.at(i, 2 + j);
    cost(i, m + i) = -p.at(i, 1);
    cost(i, m + n + i) = -p.at(i, 0);
  }
  std::vector<AssociationMap> out;
  for (const Assignment& a : murty_k_best(cost, k)) {
    AssociationMap g(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int c = a.col_of_row[static_cast<std::size_t>(i)];
      g[static_cast<std::size_t>(i)] = c < m ? c + 1 : (c < m + n ? 0 : -1);
    }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace unisat
