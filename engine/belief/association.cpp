#include "engine/belief/association.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "engine/core/log_math.h"
#include "engine/belief/murty.h"

namespace unisat {

double AssociationProblem::log_weight(const int* gamma) const {
  double s = 0.0;
  for (int i = 0; i < rows; ++i) s += at(i, gamma[i] + 1);
  return s;
}

void AssociationMaps::sort_unique() {
  if (count < 2) return;
  const auto n = static_cast<std::size_t>(rows);
  std::vector<std::size_t> idx(count);
  for (std::size_t k = 0; k < count; ++k) idx[k] = k;
  auto less = [&](std::size_t a, std::size_t b) {
    return std::lexicographical_compare(flat.begin() + static_cast<std::ptrdiff_t>(a * n), flat.begin() + static_cast<std::ptrdiff_t>((a + 1) * n),
                                        flat.begin() + static_cast<std::ptrdiff_t>(b * n), flat.begin() + static_cast<std::ptrdiff_t>((b + 1) * n));
  };
  std::sort(idx.begin(), idx.end(), less);
  std::vector<int> out;
  out.reserve(flat.size());
  std::size_t kept = 0;
  for (std::size_t k = 0; k < count; ++k) {
    if (k > 0 && !less(idx[k - 1], idx[k])) continue;  // equal to the previous one
    out.insert(out.end(), flat.begin() + static_cast<std::ptrdiff_t>(idx[k] * n), flat.begin() + static_cast<std::ptrdiff_t>((idx[k] + 1) * n));
    ++kept;
  }
  flat = std::move(out);
  count = kept;
}

std::vector<AssociationMap> AssociationMaps::to_vectors() const {
  std::vector<AssociationMap> out;
  for (std::size_t k = 0; k < count; ++k) out.emplace_back((*this)[k], (*this)[k] + rows);
  return out;
}

void gibbs_associations(const AssociationProblem& p, int samples, Rng& rng, AssociationMaps& out) {
  const int n = p.rows, m = p.meas, nc = p.cols();
  out.reset(n);
  // Scratch kept by the thread: the filter calls this once per parent hypothesis, often for a
  // handful of sweeps.
  thread_local AssociationMap gamma;
  thread_local std::vector<int> used_by;
  thread_local std::vector<double> w, prob;
  gamma.assign(static_cast<std::size_t>(n), 0);
  used_by.assign(static_cast<std::size_t>(m), -1);
  for (int i = 0; i < n; ++i) gamma[static_cast<std::size_t>(i)] = p.at(i, 1) >= p.at(i, 0) ? 0 : -1;
  if (p.log_weight(gamma) > kNegInf) out.push(gamma.data());
  if (samples <= 1) return;
  // Each row's factors once, relative to the row's largest (Vo, Vo and Hoang 2017 draw from
  // eta_i(.) restricted to the free columns at every sweep; only that restriction changes).
  w.resize(static_cast<std::size_t>(n * nc));
  for (int i = 0; i < n; ++i) {
    double mx = kNegInf;
    for (int c = 0; c < nc; ++c) mx = std::max(mx, p.at(i, c));
    for (int c = 0; c < nc; ++c) {
      const double v = p.at(i, c);
      w[static_cast<std::size_t>(i * nc + c)] = v == kNegInf || mx == kNegInf ? 0.0 : std::exp(v - mx);
    }
  }
  prob.resize(static_cast<std::size_t>(nc));
  for (int s = 1; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      int& gi = gamma[static_cast<std::size_t>(i)];
      if (gi > 0) used_by[static_cast<std::size_t>(gi - 1)] = -1;
      double total = 0.0;
      const double* wi = w.data() + static_cast<std::ptrdiff_t>(i * nc);
      for (int c = 0; c < nc; ++c) {
        const bool free = c < 2 || used_by[static_cast<std::size_t>(c - 2)] < 0;
        total += prob[static_cast<std::size_t>(c)] = free ? wi[c] : 0.0;
      }
      if (!(total > 0.0)) {
        // The free options underflowed against the row's best (taken by another row): weigh
        // them against the best free one instead.
        double mx = kNegInf;
        for (int c = 0; c < nc; ++c) {
          const bool free = c < 2 || used_by[static_cast<std::size_t>(c - 2)] < 0;
          if (free) mx = std::max(mx, p.at(i, c));
        }
        if (mx == kNegInf) {  // no feasible option (P_D = 1 cases)
          out.sort_unique();
          return;
        }
        total = 0.0;
        for (int c = 0; c < nc; ++c) {
          const bool free = c < 2 || used_by[static_cast<std::size_t>(c - 2)] < 0;
          const double v = free ? p.at(i, c) : kNegInf;
          total += prob[static_cast<std::size_t>(c)] = v == kNegInf ? 0.0 : std::exp(v - mx);
        }
      }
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
    out.push(gamma.data());
  }
  out.sort_unique();
}

std::vector<AssociationMap> gibbs_associations(const AssociationProblem& p, int samples, Rng& rng) {
  AssociationMaps out;
  gibbs_associations(p, samples, rng, out);
  return out.to_vectors();
}

std::optional<std::vector<AssociationMap>> all_associations(const AssociationProblem& p, double limit) {
  AssociationMaps out;
  if (!all_associations(p, limit, out)) return std::nullopt;
  return out.to_vectors();
}

bool all_associations(const AssociationProblem& p, double limit, AssociationMaps& out) {
  const int n = p.rows, m = p.meas, nc = p.cols();
  double bound = 1.0;
  for (int i = 0; i < n && bound <= limit; ++i) {
    int options = 0;
    for (int c = 0; c < nc; ++c) options += p.at(i, c) > kNegInf ? 1 : 0;
    bound *= options;
  }
  if (bound > limit) return false;
  out.reset(n);
  if (bound == 0.0) return true;  // a row with no option: no map has weight
  AssociationMap gamma(static_cast<std::size_t>(n));
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  // Depth-first over the rows; column order -1, 0, 1..m gives the maps in lexicographic order.
  auto rec = [&](auto&& self, int i) -> void {
    if (i == n) {
      out.push(gamma.data());
      return;
    }
    for (int c = 0; c < nc; ++c) {
      if (p.at(i, c) == kNegInf) continue;
      const int g = c - 1;
      if (g > 0 && used[static_cast<std::size_t>(g - 1)]) continue;
      if (g > 0) used[static_cast<std::size_t>(g - 1)] = 1;
      gamma[static_cast<std::size_t>(i)] = g;
      self(self, i + 1);
      if (g > 0) used[static_cast<std::size_t>(g - 1)] = 0;
    }
  };
  rec(rec, 0);
  return true;
}

void murty_associations(const AssociationProblem& p, int k, AssociationMaps& out) {
  out.reset(p.rows);
  for (const auto& g : murty_associations(p, k)) out.push(g.data());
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
