#include "engine/belief/glmb.h"

#include <cmath>

#include "engine/core/log_math.h"

namespace unisat {

std::vector<double> Glmb::cardinality() const {
  std::size_t nmax = 0;
  for (const auto& h : hyps) nmax = std::max(nmax, h.tracks.size());
  std::vector<double> pmf(nmax + 1, 0.0);
  for (const auto& h : hyps) pmf[h.tracks.size()] += std::exp(h.log_w);
  return pmf;
}

double Glmb::normalise() {
  std::vector<double> lw;
  lw.reserve(hyps.size());
  for (const auto& h : hyps) lw.push_back(h.log_w);
  const double total = log_sum_exp(lw);
  if (total == kNegInf) return total;
  for (auto& h : hyps) h.log_w -= total;
  return total;
}

double Glmb::total_weight() const {
  double s = 0.0;
  for (const auto& h : hyps) s += std::exp(h.log_w);
  return s;
}

}  // namespace unisat
