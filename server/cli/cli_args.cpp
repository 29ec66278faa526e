#include "server/cli/cli_args.h"

#include <spdlog/spdlog.h>

#include <charconv>
#include <cstdio>

namespace unisat::cli {

std::optional<Args> parse_args(const std::vector<std::string>& argv, const std::set<std::string>& with_value,
                               const std::set<std::string>& switches, std::string& error) {
  Args a;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& f = argv[i];
    if (with_value.count(f)) {
      if (i + 1 >= argv.size()) {
        error = f + " needs a value";
        return std::nullopt;
      }
      if (a.values.count(f)) {
        error = f + " is given twice";
        return std::nullopt;
      }
      a.values[f] = argv[++i];
    } else if (switches.count(f)) {
      a.switches.insert(f);
    } else {
      error = "unknown argument '" + f + "'";
      return std::nullopt;
    }
  }
  return a;
}

int usage_error(const char* command, const char* usage, const std::string& msg) {
  spdlog::error("{}: {}", command, msg);
  std::fprintf(stderr, "%s\n", usage);
  return 2;
}

std::optional<unsigned long long> parse_seed(const std::string& s) {
  unsigned long long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

std::optional<std::string> read_seed(const Args& args, std::uint64_t& seed) {
  const auto s = args.get("--seed");
  if (!s) return std::nullopt;
  const auto v = parse_seed(*s);
  if (!v) return "--seed must be a non-negative integer, got '" + *s + "'";
  seed = *v;
  return std::nullopt;
}

}  // namespace unisat::cli
