// `unisat ospa2`: the OSPA(2) curve (engine/ospa2.h) between a file of true tracks and a file
// of estimated tracks.
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

/// Returns the process exit code: 0 on success, 2 on bad arguments or input.
int run_ospa2(const std::vector<std::string>& args);

}  // namespace unisat::cli
