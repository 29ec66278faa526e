// Differential entropy of an LMB (science brief section 4, eq. 7 with the signs the right
// way round), in nats with the hyper-volume unit K = 1 m^2 on the position:
//
//   h(X) = sum_l [ -r_l ln r_l - (1 - r_l) ln(1 - r_l) + r_l H(p_l) ]
//
//   GM track:  H(p) = 0.5 ln det(2 pi e Sigma_pos), Sigma_pos the 2x2 position covariance.
//   SMC track: the histogram (plug-in) estimator on square cells of side a (metres):
//              H(p) = -sum_c P_c ln(P_c / a^2),  P_c = sum of the weights of the particles in cell c.
//              With one particle per cell this is the paper's -w' ln w plus ln a^2, so it
//              keeps the paper's behaviour and gives it units that agree with the GM term.
// The filter's reported entropy and the planner's reward use these same functions.
#pragma once

#include "engine/belief/lmb.h"
#include "engine/core/state.h"

namespace unisat {

/// -r ln r - (1 - r) ln(1 - r), 0 at r = 0 and r = 1.
double bernoulli_entropy(double r);
/// 0.5 ln det(2 pi e Sigma) for a 2x2 position covariance.
double gaussian_entropy(const Mat2& cov_m2);
/// Histogram estimator of the position entropy of a weighted particle cloud.
double cloud_entropy(const ParticleCloud& c, double cell_m);
/// H(p_l) of one LMB component.
double density_entropy(const TrackDensity& d, double cell_m);
/// h(X) of a whole LMB.
double lmb_entropy(const Lmb& lmb, double cell_m);

}  // namespace unisat
