// Parameters of the GLMB filter and of adaptive birth, with their documented defaults.
#pragma once

#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat {

enum class AssociationMethod {
  Gibbs,  ///< Gibbs sampling of association maps (Vo, Vo and Hoang 2017), the default
  Murty,  ///< ranked assignment, k best maps per hypothesis (Murty 1968)
};

/// Estimator of the entropy of an SMC track's density (entropy.h).
enum class SmcEntropy {
  Weights,    ///< the paper's -w' ln(r w) over the particle weights
  Histogram,  ///< the plug-in estimator on entropy_cell_m cells, -sum_c P_c ln(P_c / a^2)
};

struct FilterParams {
  int particles = 1000;          ///< particles per SMC track
  int max_hypotheses = 1000;     ///< H_max: hypotheses kept after each step and at start
  AssociationMethod association = AssociationMethod::Gibbs;
  double prune_threshold = 1e-9;  ///< hypotheses with a normalised weight below are dropped
  /// An SMC track whose position spread sqrt(trace Sigma_pos) falls below this (metres)
  /// becomes a GM track by moment matching.
  double gm_threshold_m = 10.0;
  /// Resample an SMC track when its effective sample size falls below this fraction of N.
  double resample_ess_ratio = 0.5;
  /// Estimator of the SMC tracks' entropy, in the filter's reported entropy and the planner's
  /// reward alike (entropy.h).
  SmcEntropy smc_entropy = SmcEntropy::Weights;
  /// Cell side (metres) of the histogram estimator of SMC track entropy (see entropy.h).
  double entropy_cell_m = 10.0;
  /// Gate: a detection can be assigned to a track only inside the track's chi-square bound
  /// of this probability (2 degrees of freedom: -2 ln(1 - gate), 13.8 at 0.999); 1 = no gate.
  /// Detections outside every gate of two factors do not couple them (glmb_filter.h).
  double gate = 0.999;

  Validation validate() const;
};

/// How adaptive birth gives each unexplained measurement its existence (glmb_filter.h).
enum class BirthRule {
  /// At most lambda_b births expected per scan, spread over the measurements in proportion to
  /// how little the tracks explain them: r_B(z) = (1 - r_U(z)) min(r_b, lambda_b / sum_z'
  /// (1 - r_U(z'))), Reuter et al. (2014, eq. 75) under clutter (adaptive_birth.h). The default.
  Spread,
  /// Each measurement a birth of its own, r_B(z) = r_b (1 - r_U(z)): the expected births of a
  /// scan grow with its clutter (30 false detections, r_b 0.03: 0.9 births a scan). The rule
  /// before issue 31.
  PerMeasurement,
};

struct BirthParams {
  /// Most birth places, given and learnt together.
  static constexpr std::size_t kMaxPlaces = 1000;
  bool enabled = true;
  BirthRule rule = BirthRule::Spread;
  /// Birth places (birth_places.h): where objects are known to enter (a gate, a road, a
  /// trail head). Each place the sensor sees is a birth of existence r_b in every prediction,
  /// at the place, so an object that enters there is a track at its first detection. Adaptive
  /// birth from the measurements goes on beside them (lambda_b 0 turns it off).
  std::vector<Vec2> places_m;
  /// Learn more places from where births became tracks (birth_places.h); each learnt place a
  /// birth of existence min(r_b, its starts / the scans it was seen).
  bool learn_places = false;
  /// Largest existence of a birth (r_B,max); r_U(z) is the probability that measurement z was
  /// associated to an existing track.
  double r_b = 0.05;
  /// lambda_b: the expected number of objects born (entering unannounced) per scan, Spread only.
  double lambda_b = 0.2;
  /// Standard deviation (metres) of the birth position around the measurement; 0 means
  /// the sensor's sigma.
  double sigma_m = 0.0;

  Validation validate() const;
};

}  // namespace unisat
