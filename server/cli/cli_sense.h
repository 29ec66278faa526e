// `unisat sense`: the simulated detector of a live mission flown by a real or simulated
// autopilot (engine/simulation/sensed_world.h).
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

int run_sense(const std::vector<std::string>& args);

}  // namespace unisat::cli
