// `unisat bench`: the Monte Carlo study (runs x scenarios x planners), sharding and merge.
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

int run_bench(const std::vector<std::string>& args);

}  // namespace unisat::cli
