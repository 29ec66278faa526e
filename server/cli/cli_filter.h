// `unisat filter`: runs the belief filter over recorded scans.
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

/// Returns the process exit code: 0 on success, 2 on bad arguments or input.
int run_filter(const std::vector<std::string>& args);

}  // namespace unisat::cli
