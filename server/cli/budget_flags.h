// The cost budget's flags (engine/loop/mission_cost.h), read the same way by `unisat serve`
// (with its environment and config file) and by the engine's subcommands (simulate, bench,
// filter), so that the CLI refuses what the server refuses.
#pragma once

#include <functional>
#include <optional>
#include <set>
#include <string>

#include "engine/loop/mission_cost.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {

/// --max-particles, --max-hypotheses, --max-plan-work, --max-tick-kb.
const std::set<std::string>& budget_flags();

/// Sets `budget` from the flags present in `args`; an error names the flag (and, through
/// `from`, where its value came from) when a value is not a positive number.
std::optional<std::string> read_budget(const Args& args, CostBudget& budget,
                                       const std::function<std::string(const char*)>& from = {});

/// The usage lines of the flags, for the subcommands' help.
const char* budget_usage();

}  // namespace unisat::cli
