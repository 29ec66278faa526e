// Search theory's readout of the belief, per prior cluster (the operator's "area") and for
// the whole mission (Koopman; the IAMSAR manual's POA, POD and POS), computed exactly from
// the factored GLMB every tick.
//
// An object still expected is an SMC label of its cluster; a found one a GM label. For a
// cluster c with prior cardinality pmf rho_c:
//
//   E0_c   = sum_n n rho_c(n)                      objects expected at the start
//   E_c    = sum_h w_h #(SMC labels of c in h)     objects expected and not found, now
//   POA0_c = 1 - rho_c(0)                          P(an object is in c) at the start
//   POA_c  = sum_h w_h [h holds an SMC label of c] P(an unfound object is in c), now
//   POD_c  = 1 - E_c / E0_c                        the cumulative probability of detection:
//            the share of c's expected objects the search has found or ruled out,
//            of which found_c / E0_c by detections (found_c = sum_h w_h #(GM labels of c))
//            and the rest by negative information (and found objects lost since)
//   POS_c  = POA0_c * POD_c                        the cumulative probability of success
//
// and for the mission, with the factors f independent,
//
//   P(all found)       = prod_f sum_{h in f} w_h [h holds no SMC label]
//   expected remaining = sum_c E_c (+ SMC birth labels, none in today's models).
//
// Objects born outside the prior (birth labels) are the "rest of the world": found there
// means sum_h w_h #(GM birth labels in h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/belief/factored_glmb.h"
#include "engine/belief/lmb.h"
#include "engine/models/population_prior.h"
#include "engine/models/stop_rule.h"

namespace unisat {

struct AreaStatus {
  int cluster = 0;
  std::string name;
  double expected_start = 0.0;  ///< E0_c
  double expected = 0.0;        ///< E_c
  double poa_start = 0.0;       ///< POA0_c
  double poa = 0.0;             ///< POA_c
  double found = 0.0;           ///< found_c: expected number of GM labels of c
  double pod() const { return expected_start > 0.0 ? 1.0 - expected / expected_start : 0.0; }
  double pod_detection() const { return expected_start > 0.0 ? found / expected_start : 0.0; }
  double pod_negative() const { return pod() - pod_detection(); }
  double pos() const { return poa_start * pod(); }
};

struct SearchStatus {
  std::vector<AreaStatus> areas;  ///< one per prior cluster, in cluster order
  double p_all_found = 1.0;       ///< P(no SMC label)
  double expected_remaining = 0.0;
  double found_prior = 0.0;       ///< sum_c found_c
  double found_outside = 0.0;     ///< GM birth labels: objects born outside the prior
};

/// The readout of `belief` against the prior it started from.
SearchStatus search_status(const FactoredGlmb& belief, const PopulationPrior& prior);

/// The same quantities from an LMB, whose labels are independent by construction: E_c and
/// found_c are exact (sum of r times the SMC or GM share), POA_c = 1 - prod (1 - r smc_weight)
/// over c's labels and P(all found) = prod over all labels of (1 - r smc_weight). The
/// planner's predictions (a rollout's belief is an LMB) use it.
SearchStatus search_status(const Lmb& lmb, const PopulationPrior& prior);

/// Why `rule` stops the mission on `s` ("P(all found) 0.9512 >= 0.95"; the first bound met,
/// P(all found) before expected remaining), or nullopt when it does not (or is empty).
std::optional<std::string> stop_reason(const StopRule& rule, const SearchStatus& s);

}  // namespace unisat
