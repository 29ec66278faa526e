// Differential entropy of an LMB (science brief section 4, eq. 7 of the paper with the signs
// the right way round), in nats:
//
//   h(X) = sum_l [ -r_l ln r_l - (1 - r_l) ln(1 - r_l) + r_l H(p_l) ]
//
//   GM part:  H = 0.5 ln det(2 pi e Sigma_pos), K = 1 m^2 on the position.
//   SMC part, two estimators (FilterParams::smc_entropy):
//     weights    the paper's <p, ln(K p)> = w' ln(r w) with its sign mended:
//                H = -w' ln(r w) = -w' ln w - ln r, w the particle weights (sum 1). Each
//                particle is an atom of probability r w_i, so r H = -sum_i (r w_i) ln(r w_i):
//                confirming an expected object (r -> 1, the cloud's weight on few particles)
//                lowers h, as a search reward must.
//     histogram  the plug-in estimator on square cells of side a (metres),
//                H = -sum_c P_c ln(P_c / a^2), P_c the weight in cell c: a differential
//                entropy in the GM part's units, which does not depend on r.
//   A label with several parts (science brief section 4: a mixture, never one Gaussian):
//     H(p) = H2(pi_s) + pi_s H_s + (1 - pi_s) H_g,
//   pi_s the SMC part's weight, H2 the entropy of the split (pi_s, 1 - pi_s), H_g the
//   entropy of the GM part. This grouping is exact when the parts do not overlap (the SMC
//   histories of a label are the ones where it was missed, whose cloud has lost its mass
//   where the GM histories' detections are) and an upper bound otherwise (Huber et al. 2008).
//   H_g of several Gaussians by the unscented estimator of Huber et al. (2008):
//     H_g = -sum_k pi_k (1/4) sum_{s=1..4} ln p(x_{k,s}),  x_{k,s} = m_k +- sqrt(2) L_k e_i,
//   L_k L_k' = Sigma_k: exact for one Gaussian, for coincident components and for components
//   far apart (H_g = sum pi_k H_k + H(pi)).
// The filter's reported entropy and the planner's reward use these same functions.
#pragma once

#include <span>
#include <vector>

#include "engine/belief/lmb.h"
#include "engine/core/state.h"
#include "engine/models/filter_params.h"

namespace unisat {

struct EntropyParams {
  SmcEntropy smc = SmcEntropy::Weights;
  double cell_m = 10.0;  ///< histogram cell side (metres)

  static EntropyParams of(const FilterParams& fp) { return {fp.smc_entropy, fp.entropy_cell_m}; }
};

/// -r ln r - (1 - r) ln(1 - r), 0 at r = 0 and r = 1.
double bernoulli_entropy(double r);
/// 0.5 ln det(2 pi e Sigma) for a 2x2 position covariance.
double gaussian_entropy(const Mat2& cov_m2);
/// Histogram estimator of the position entropy of a weighted particle cloud.
double cloud_entropy(const ParticleCloud& c, double cell_m);
/// The same over positions and normalised log-weights given apart.
double cloud_entropy(std::span<const double> px, std::span<const double> py, std::span<const double> log_w,
                     double cell_m);
/// -w' ln w of a cloud's normalised weights.
double weights_entropy(const ParticleCloud& c);
double weights_entropy(std::span<const double> log_w);
/// The SMC part's own figure: weights_entropy or cloud_entropy, as `p` says (before the
/// paper's -ln r, which smc_part_entropy adds).
double smc_part_figure(const ParticleCloud& c, const EntropyParams& p);
/// H of the SMC part given its figure and the label's r (weights: figure - ln r).
double smc_part_entropy(double figure, double r, const EntropyParams& p);
/// Position entropy of a Gaussian mixture (weights summing to 1): the unscented estimator.
double gaussian_mixture_entropy(const std::vector<GaussianPart>& parts);
/// H(p) of a label from its parts: smc_weight, the SMC figure, the GM part's entropy.
double mixture_entropy(double r, double smc_weight, double smc_figure, double gm_entropy, const EntropyParams& p);
/// The label's term of h(X): H2(r) + r H(p) (0 at r = 0).
double label_entropy(double r, double H);
/// H(p_l) of one LMB component.
double component_entropy(const LmbComponent& c, const EntropyParams& p);
/// h(X) of a whole LMB.
double lmb_entropy(const Lmb& lmb, const EntropyParams& p);

}  // namespace unisat
