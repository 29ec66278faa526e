#include "engine/belief/track.h"

namespace unisat {

Gaussian Track::moments() const {
  if (const auto* c = cloud()) return c->moments();
  return *gaussian();
}

}  // namespace unisat
