// Minimal command-line parsing for the subcommands: "--flag value" pairs and boolean
// switches, with unknown flags and missing values reported as errors.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace unisat::cli {

struct Args {
  std::map<std::string, std::string> values;
  std::set<std::string> switches;

  std::optional<std::string> get(const std::string& flag) const {
    auto it = values.find(flag);
    if (it == values.end()) return std::nullopt;
    return it->second;
  }
  bool has(const std::string& flag) const { return switches.count(flag) > 0; }
};

/// Parses argv[first..] given the flags that take a value and the switches. On error,
/// returns nullopt and sets `error`.
std::optional<Args> parse_args(const std::vector<std::string>& argv, const std::set<std::string>& with_value,
                               const std::set<std::string>& switches, std::string& error);

/// Reports a usage error of a subcommand (the message through spdlog, then the usage text on
/// stderr) and returns the exit status for it, 2.
int usage_error(const char* command, const char* usage, const std::string& msg);

/// Parses a non-negative integer seed; nullopt when the text is not one.
std::optional<unsigned long long> parse_seed(const std::string& s);

/// Reads `--seed` into `seed` when it is given (`seed` is left as it is otherwise); the error
/// message when its text is not a non-negative integer.
std::optional<std::string> read_seed(const Args& args, std::uint64_t& seed);

}  // namespace unisat::cli
