// Adaptive birth (science brief section 2): objects no prior expected enter as birth
// candidates made from the measurements that no track explains well, placed at the
// measurement, joining the next step's joint prediction-update (glmb_filter.h).
//
// r_U(z) is the probability that measurement z was associated to an existing track (the
// weight of the updated hypotheses that assign it); u(z) = 1 - r_U(z) is how unexplained it
// is. BirthParams::rule gives each candidate its existence r_B(z):
//
//   Spread (the default):
//       r_B(z) = u(z) min(r_b, lambda_b / sum_z' u(z')),
//     so that a scan expects at most lambda_b births however much clutter it holds. Where
//     lambda_b / sum u < r_b (a scan with more than lambda_b / r_b unexplained measurements,
//     4 with the defaults) it is Reuter et al.'s adaptive birth (2014, eq. 75),
//     min(r_b, lambda_b u(z) / sum u), exactly; below that, it is PerMeasurement. Reuter's
//     form gives every measurement of a sparse scan r_b whatever its u(z): a detection the
//     tracks explain (u = 0.01) alone in its scan would be a birth of r_b beside its track.
//     Measured over the study's six scenarios (30 runs, both planners), that form changed every
//     figure and lowered P(all found) at T in all twelve rows; this one left the table as it was.
//   PerMeasurement (the rule before issue 31):
//       r_B(z) = r_b u(z),
//     so that a scan of n unexplained measurements expects n r_b births.
//
// Why the rule matters under clutter: a candidate's existence after the next scan, when a
// detection z' falls in its gate, is r' = r_B L / (1 - r_B + r_B L) with L = P_D g(z' | .) /
// kappa(z'). Under PerMeasurement every false detection is a candidate of r_b, and a false
// detection of the next scan that falls near one (L of a few tens on a 2 km square with 30
// false detections a scan) makes it a track of existence 0.5 and more: a false track in the
// estimate. Under Spread the candidates get r_B = lambda_b / 30 and such a pair stays below
// 0.5 (0.31 at the centre of the gate there, L = 68); a real object needs one more detection
// (tests/engine/belief/test_adaptive_birth.cpp shows both).
//
// Reference: S. Reuter, B.-T. Vo, B.-N. Vo, K. Dietmayer, "The labeled multi-Bernoulli
// filter", IEEE Trans. Signal Processing 62(12):3246-3260, 2014, section IV.
#pragma once

#include <vector>

#include "engine/models/filter_params.h"

namespace unisat {

/// r_B(z) for each measurement of a scan from its u(z) = 1 - r_U(z) in [0, 1], by p.rule.
std::vector<double> birth_existence(const BirthParams& p, const std::vector<double>& unexplained);

}  // namespace unisat
