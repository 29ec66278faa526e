// Multi-object estimate (science brief section 3): the MAP cardinality n*, then the labels
// and densities of the highest-weight hypothesis of cardinality n*; existence
// probabilities come from the LMB approximation.
//
// For a factored belief (factored_glmb.h) the hypothesis is the product's: one hypothesis
// per factor, their sizes summing to n*, with the largest product of weights, found by
// dynamic programming over the factors without forming the product.
#pragma once

#include <vector>

#include "engine/belief/factored_glmb.h"
#include "engine/belief/glmb.h"
#include "engine/belief/lmb.h"

namespace unisat {

struct Estimate {
  Label label;
  TrackKind kind = TrackKind::Smc;
  Gaussian moments;  ///< mean and covariance of the 4-D state
  double r = 0.0;    ///< existence probability of the label
};

/// Estimates sorted by label.
std::vector<Estimate> estimate(const Glmb& g, const Lmb& lmb);
std::vector<Estimate> estimate(const FactoredGlmb& g, const Lmb& lmb);

/// argmax_n of a pmf (the smallest n on ties).
int map_cardinality(const std::vector<double>& pmf);

}  // namespace unisat
