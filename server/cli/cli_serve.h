// `unisat serve`: the HTTP/WebSocket mission server (docs/operations.md).
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

int run_serve(const std::vector<std::string>& argv);

}  // namespace unisat::cli
