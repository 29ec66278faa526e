// An SVG plot of mean OSPA(2) over time with its 95% confidence band, one panel per
// scenario and one colour per planner. Plain text; no library.
#pragma once

#include <string>
#include <vector>

#include "engine/simulation/monte_carlo.h"

namespace unisat::cli {

std::string ospa2_svg(const std::vector<Aggregate>& aggregates, double cutoff_m);

}  // namespace unisat::cli
