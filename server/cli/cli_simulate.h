// `unisat simulate`: one simulated mission of a scenario with a planner.
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

int run_simulate(const std::vector<std::string>& args);

}  // namespace unisat::cli
