// Initial GLMB from the population prior (science brief section 3).
//
// Cluster c gets labels l_{c,1..N_c}, each with its own particle cloud sampled from the
// cluster's spatial density. The prior labels of one cluster are exchangeable, so the
// nested label sets {l_{c,1}..l_{c,k}} with weight rho_c(k) give the same unlabelled
// multi-object distribution as all C(N_c, k) subsets with weight rho_c(k)/C(N_c, k), with
// N_c + 1 hypotheses instead of 2^N_c. Clusters are independent: a joint hypothesis picks
// one k per cluster with weight prod_c rho_c(k_c). When the product holds more than
// H_max combinations, the highest-weight ones are kept (exact k-best enumeration) and
// renormalised; the mass dropped is reported.
#pragma once

#include <cstddef>

#include "engine/models/filter_params.h"
#include "engine/belief/glmb.h"
#include "engine/models/motion_model.h"
#include "engine/models/population_prior.h"
#include "engine/core/rng.h"

namespace unisat {

struct BeliefInit {
  Glmb glmb;
  double dropped_mass = 0.0;        ///< prior probability mass removed by the cap
  double full_hypotheses = 0.0;     ///< prod_c (number of k with rho_c(k) > 0), before the cap
};

BeliefInit initialise_belief(const PopulationPrior& prior, const FilterParams& fp,
                             const MotionModel& motion, Rng& rng);

}  // namespace unisat
