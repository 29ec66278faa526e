// The belief as a product of independent GLMB factors.
//
// Labels that no scan has coupled are independent, and the GLMB of independent label sets
// is the product of their GLMBs (Vo and Vo 2013, the multi-object density of a union of
// independent labelled sets is the product of theirs):
//
//   pi(X) = prod_f pi_f(X_f),   X_f = the objects of X whose labels belong to factor f.
//
// The filter starts with one factor per prior cluster, updates jointly only the factors
// whose tracks a scan can see (merging those that one detection couples) and truncates
// inside a factor. A factor the sensor does not see keeps its weights exactly, so the prior
// of an unseen cluster is never biased by truncation, and 5 clusters of 4 options are 20
// hypotheses instead of 4^5 = 1024. Everything a client reads (the cardinality pmf, the
// LMB, the estimate) is that of the product, computed here without forming it.
#pragma once

#include <vector>

#include "engine/belief/glmb.h"

namespace unisat {

struct FactoredGlmb {
  int t = 0;  ///< time step of the belief
  /// Factors with disjoint labels, each normalised. An empty list is the empty set with
  /// probability 1.
  std::vector<Glmb> factors;

  /// Pr(|X| = n): the convolution of the factors' cardinality pmfs.
  std::vector<double> cardinality() const;
  /// Hypotheses held (the sum over factors, not the size of their product).
  int hypotheses() const;
  /// Distinct tracks held (the sum over factors).
  int tracks() const;
  /// Number of hypotheses of the product, prod_f |H_f| (a double: it can be huge).
  double joint_hypotheses() const;
};

/// The product of `factors` as one GLMB: its hypotheses are the unions of one hypothesis per
/// factor with the product of their weights, its track table the factors' whole tables one
/// after the other (factor k's track i at offset_k + i, used or not). When the product holds more than `cap` hypotheses the `cap` heaviest are kept
/// (exact best-first enumeration, ties broken by factor hypothesis order) and renormalised;
/// `dropped` (when given) receives the probability mass removed. Factors must be normalised.
Glmb glmb_product(const std::vector<const Glmb*>& factors, int cap, double* dropped = nullptr);

/// The product of all factors of `g` (tests, and callers that need one GLMB), with only the
/// tracks its hypotheses use.
Glmb joint_glmb(const FactoredGlmb& g, int cap, double* dropped = nullptr);

}  // namespace unisat
