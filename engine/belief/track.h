// A track of the GLMB: a label with one single-object density, either a particle cloud
// (SMC track: an object expected but not yet found) or a Gaussian (GM track: a found
// object). Densities are shared between hypotheses through the GLMB's track table, keyed
// by (label, association history), so the particle work of an update is done once per
// distinct track, not once per hypothesis (Vo and Vo 2013).
#pragma once

#include <memory>
#include <variant>

#include "engine/belief/label.h"
#include "engine/belief/particle_cloud.h"
#include "engine/core/state.h"

namespace unisat {

using TrackDensity = std::variant<ParticleCloud, Gaussian>;

enum class TrackKind { Smc, Gm };

struct Track {
  Label label;
  std::shared_ptr<TrackDensity> density;

  TrackKind kind() const {
    return std::holds_alternative<ParticleCloud>(*density) ? TrackKind::Smc : TrackKind::Gm;
  }
  const ParticleCloud* cloud() const { return std::get_if<ParticleCloud>(density.get()); }
  const Gaussian* gaussian() const { return std::get_if<Gaussian>(density.get()); }
  /// Mean and covariance of the state (moment matched for clouds).
  Gaussian moments() const;
};

inline const char* kind_name(TrackKind k) { return k == TrackKind::Smc ? "smc" : "gm"; }

}  // namespace unisat
