// Initial GLMB from the population prior (science brief section 3).
//
// Cluster c gets labels l_{c,1..N_c}, each with its own particle cloud sampled from the
// cluster's spatial density. The prior labels of one cluster are exchangeable, so the
// nested label sets {l_{c,1}..l_{c,k}} with weight rho_c(k) give the same unlabelled
// multi-object distribution as all C(N_c, k) subsets with weight rho_c(k)/C(N_c, k), with
// N_c + 1 hypotheses instead of 2^N_c. Clusters are independent, so the belief starts as
// their product (factored_glmb.h): one factor per cluster with labels, whose hypotheses are
// the nested sets with weight rho_c(k), never truncated across clusters (the joint GLMB would
// hold prod_c (N_c + 1) hypotheses). A cluster with more than H_max options keeps the H_max
// heaviest, renormalised; the mass dropped is reported.
#pragma once

#include <cstddef>

#include "engine/models/filter_params.h"
#include "engine/belief/factored_glmb.h"
#include "engine/models/motion_model.h"
#include "engine/models/population_prior.h"
#include "engine/core/rng.h"

namespace unisat {

struct BeliefInit {
  FactoredGlmb glmb;
  double dropped_mass = 0.0;        ///< prior probability mass removed by the cap (1 - prod_c kept_c)
  double full_hypotheses = 0.0;     ///< prod_c (number of k with rho_c(k) > 0): the joint GLMB's size
};

BeliefInit initialise_belief(const PopulationPrior& prior, const FilterParams& fp,
                             const MotionModel& motion, Rng& rng);

}  // namespace unisat
