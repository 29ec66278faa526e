// GLMB to LMB conversion (Reuter et al. 2014): for every label l,
//   r_l = sum of the weights of the hypotheses that contain l,
//   p_l = (1 / r_l) sum_h w_h p_l^{(h)}  (the weight-averaged mixture of its densities),
// which keeps the first moment (PHD) of the GLMB.
//
// Representation of p_l: when all of l's densities are particle clouds, the exact mixture
// as one pooled cloud (weights pi_h w_i); when all are Gaussians, the moment-matched
// Gaussian (science brief section 4); when they are mixed (a label detected in some
// hypotheses and missed in others, a transient state), the moment-matched Gaussian of the
// whole mixture.
#pragma once

#include <vector>

#include "engine/belief/glmb.h"

namespace unisat {

struct LmbComponent {
  Label label;
  double r = 0.0;
  TrackDensity density;

  TrackKind kind() const {
    return std::holds_alternative<ParticleCloud>(density) ? TrackKind::Smc : TrackKind::Gm;
  }
  Gaussian moments() const {
    if (const auto* c = std::get_if<ParticleCloud>(&density)) return c->moments();
    return std::get<Gaussian>(density);
  }
};

struct Lmb {
  std::vector<LmbComponent> components;  ///< sorted by label
};

Lmb to_lmb(const Glmb& g);

}  // namespace unisat
