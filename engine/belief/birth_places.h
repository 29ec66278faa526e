// Learnt birth places (BirthPlaceMode::Learned): where objects have entered before, they
// are likely to enter again (a road, a gate, a trail head), and a filter told nothing can
// learn it from its own tracks.
//
// Adaptive birth makes a candidate from a measurement no track explains; under clutter that
// candidate is weak (r_B = lambda_b / (unexplained measurements), adaptive_birth.h), so an
// object is a track at its third detection. A filter told where objects enter (the GM-GLMB
// demo's four birth places, r_birth 0.03 at each) puts a birth there in every prediction,
// and an object entering there is a track at its first detection. Learned mode does the same
// with places learnt from the filter's own tracks: when a track born by adaptive birth first
// reaches existence 1/2, the measurement it was born from is a start; a start within the
// merge distance of a place joins it (the place moves to the mean of its starts), any other
// start is a new place. Each scan, every place the sensor can see (P_D > 0 there) is a birth
// candidate of existence r_b at the place, zero velocity with the birth's velocity spread, as
// adaptive birth's candidates are; a detection it explains is not also an adaptive birth
// (r_U(z) counts it). A place, given or learnt, makes a false track now and then where a false
// detection falls near it (on the demo scene, 30 false detections a scan over 2 km, each of
// the toolbox's four places about once in 45 scans, for a scan or two: bench_demo_scene); a
// place learnt from a false track does only that, its rate of starts falls, and it is
// forgotten once that rate is a tenth of r_b.
#pragma once

#include <vector>

#include "engine/core/state.h"

namespace unisat {

struct BirthPlace {
  Vec2 at_m = Vec2::Zero();  ///< the mean of its starts
  int starts = 0;            ///< tracks that began here
  bool given = false;        ///< given in the mission (BirthParams::places_m), not learnt
  int scans_seen = 0;        ///< scans the sensor saw it since it was learnt
  /// Its birth existence a scan: r_max for a given place; for a learnt one the rate of its
  /// starts over the scans it was seen, starts / scans_seen, at most r_max (so a place learnt
  /// from a false track, or from an object found again mid-way, fades).
  double existence(double r_max) const;
  /// A learnt place whose existence has fallen below r_max / 10 (seen 10 / r_max scans for
  /// each of its starts: 333 with r_b 0.03) is forgotten, so that the places learnt from false
  /// tracks, which a long mission under clutter keeps making, do not pile up as candidates.
  bool forgotten(double r_max) const { return !given && existence(r_max) < 0.1 * r_max; }
};

/// Adds a track's start to the places: to the nearest place within merge_m (a learnt place's
/// mean moves to the mean of its starts; a given place stays), or as a new place when there
/// are fewer than max_places. Returns the index of the place that took it, -1 for none.
int learn_birth_place(std::vector<BirthPlace>& places, const Vec2& start_m, double merge_m,
                      std::size_t max_places);

}  // namespace unisat
