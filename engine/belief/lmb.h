// GLMB to LMB conversion (Reuter et al. 2014): for every label l,
//   r_l = sum of the weights of the hypotheses that contain l,
//   p_l = (1 / r_l) sum_h w_h p_l^{(h)}  (the weight-averaged mixture of its densities),
// which keeps the first moment (PHD) of the GLMB.
//
// p_l is kept as that mixture, never collapsed (science brief section 4): its SMC histories
// pooled into one weighted particle cloud (weights pi_h w_i) and its GM histories as
// Gaussian components. A label detected in some hypotheses (a GM track) and missed in others
// (a particle cloud with a hole where the sensor looked) is both: one moment-matched
// Gaussian of the two would be wide, centred where no object is, and pay the planner for
// information the filter can never get. Gaussian histories that agree to 0.1 standard
// deviation in mean and 10% in covariance are one part (moment matched); a label with more
// than kMaxGaussianParts parts keeps the heaviest as they are, and each lighter one is merged
// (moment matching) into the kept part nearest to it in Mahalanobis distance.
#pragma once

#include <memory>
#include <vector>

#include "engine/belief/factored_glmb.h"
#include "engine/belief/glmb.h"

namespace unisat {

struct GaussianPart {
  double weight = 0.0;  ///< mixture weight within p_l
  Gaussian g;
};

struct LmbComponent {
  Label label;
  double r = 0.0;
  /// p_l = smc_weight * cloud + sum_k gm[k].weight * N(gm[k].g), smc_weight + sum_k gm[k].weight = 1.
  double smc_weight = 0.0;
  /// The SMC part (normalised); null when smc_weight = 0. A label with one SMC history shares
  /// its track's cloud (no copy).
  std::shared_ptr<const ParticleCloud> cloud;
  std::vector<GaussianPart> gm;  ///< the GM part, heaviest first

  /// A component with one density (a cloud or a Gaussian).
  static LmbComponent of(const Label& label, double r, const TrackDensity& d);
  /// A component with one shared density.
  static LmbComponent of(const Label& label, double r, const std::shared_ptr<const TrackDensity>& d);
  /// The larger part: SMC when smc_weight >= 1/2 (an object rather expected than found).
  TrackKind kind() const { return smc_weight >= 0.5 ? TrackKind::Smc : TrackKind::Gm; }
  /// Both an SMC and a GM part, or several GM parts.
  bool mixed() const { return gm.size() + (smc_weight > 0.0 ? 1 : 0) > 1; }
  /// Mean and covariance of the whole mixture p_l.
  Gaussian moments() const;
  /// Mean and covariance of the GM part alone (renormalised); requires !gm.empty().
  Gaussian gm_moments() const;
};

struct Lmb {
  std::vector<LmbComponent> components;  ///< sorted by label
};

inline constexpr std::size_t kMaxGaussianParts = 16;

Lmb to_lmb(const Glmb& g);
/// The LMB of a product of independent factors: the union of their LMBs.
Lmb to_lmb(const FactoredGlmb& g);

/// Moment matching of a weighted set of Gaussians (weights need not sum to 1).
Gaussian moment_match(const std::vector<GaussianPart>& parts);

}  // namespace unisat
