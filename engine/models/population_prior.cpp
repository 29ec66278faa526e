#include "engine/models/population_prior.h"

#include <cmath>

namespace unisat {

int Cluster::max_cardinality() const {
  for (int n = static_cast<int>(cardinality.size()) - 1; n >= 0; --n)
    if (cardinality[static_cast<std::size_t>(n)] > 0.0) return n;
  return 0;
}

double Cluster::expected_cardinality() const {
  double e = 0.0;
  for (std::size_t n = 0; n < cardinality.size(); ++n) e += static_cast<double>(n) * cardinality[n];
  return e;
}

Validation Cluster::validate() const {
  if (cardinality.empty()) return ParamError{"/cardinality", "must not be empty"};
  if (cardinality.size() > kMaxClusterCardinality + 1)
    return ParamError{"/cardinality", "has more than " + std::to_string(kMaxClusterCardinality + 1) +
                                          " entries (at most " + std::to_string(kMaxClusterCardinality) +
                                          " objects per cluster)"};
  double total = 0.0;
  for (std::size_t n = 0; n < cardinality.size(); ++n) {
    const double p = cardinality[n];
    if (!is_finite(p) || p < 0.0)
      return ParamError{"/cardinality/" + std::to_string(n), "must be a finite number >= 0"};
    total += p;
  }
  if (std::abs(total - 1.0) > 1e-6)
    return ParamError{"/cardinality", "must sum to 1 within 1e-6 (sums to " + std::to_string(total) + ")"};
  if (auto e = unisat::validate(spatial)) return e->prefixed("/spatial");
  return std::nullopt;
}

Validation PopulationPrior::validate() const {
  for (std::size_t c = 0; c < clusters.size(); ++c)
    if (auto e = clusters[c].validate()) return e->prefixed("/clusters/" + std::to_string(c));
  return std::nullopt;
}

std::vector<double> convolve(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> out(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

std::vector<double> PopulationPrior::total_cardinality() const {
  std::vector<double> total{1.0};
  for (const auto& c : clusters) {
    std::vector<double> rho(c.cardinality.begin(),
                            c.cardinality.begin() + c.max_cardinality() + 1);
    total = convolve(total, rho);
  }
  return total;
}

double PopulationPrior::expected_cardinality() const {
  double e = 0.0;
  for (const auto& c : clusters) e += c.expected_cardinality();
  return e;
}

}  // namespace unisat
