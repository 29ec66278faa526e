// The population prior (science brief section 1): clusters, each with a spatial density and
// its own cardinality distribution rho_c(n) = Pr(|X_c| = n), n = 0..N_c.
#pragma once

#include <string>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/models/spatial_density.h"

namespace unisat {

struct Cluster {
  std::string name;
  SpatialDensity spatial = GaussianSpatial{};
  std::vector<double> cardinality{1.0};  ///< rho_c(0), rho_c(1), ...

  /// N_c: the largest n with non-zero mass.
  int max_cardinality() const;
  double expected_cardinality() const;
  Validation validate() const;
};

struct PopulationPrior {
  std::vector<Cluster> clusters;

  Validation validate() const;
  /// Distribution of the total count: the convolution of the clusters' rho_c.
  std::vector<double> total_cardinality() const;
  double expected_cardinality() const;
};

/// Longest cardinality table accepted for one cluster (labels per cluster).
inline constexpr std::size_t kMaxClusterCardinality = 200;

/// Discrete convolution of two pmfs.
std::vector<double> convolve(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace unisat
