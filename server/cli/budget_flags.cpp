#include "server/cli/budget_flags.h"

#include <cmath>

namespace unisat::cli {

const std::set<std::string>& budget_flags() {
  static const std::set<std::string> f{"--max-particles", "--max-hypotheses", "--max-plan-work", "--max-tick-kb"};
  return f;
}

std::optional<std::string> read_budget(const Args& args, CostBudget& b,
                                       const std::function<std::string(const char*)>& from) {
  const auto read = [&](const char* flag, double& out, double scale) -> std::optional<std::string> {
    const auto v = args.get(flag);
    if (!v) return std::nullopt;
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || !std::isfinite(x) || x <= 0 || x > 1e15)
      return std::string(flag) + " must be a positive number up to 1e15 (1e6 and 1000000 both work)" +
             (from ? from(flag) : std::string());
    out = x * scale;
    return std::nullopt;
  };
  if (auto e = read("--max-particles", b.particles, 1)) return e;
  if (auto e = read("--max-hypotheses", b.hypotheses, 1)) return e;
  if (auto e = read("--max-plan-work", b.plan_work, 1)) return e;
  if (auto e = read("--max-tick-kb", b.tick_bytes, 1024)) return e;
  return std::nullopt;
}

const char* budget_usage() {
  return "  --max-particles N    refuse a mission of more prior particles (default 1e6)\n"
         "  --max-hypotheses N   refuse more initial hypotheses (default 2.5e4)\n"
         "  --max-plan-work N    refuse more particle evaluations per plan (default 5e8)\n"
         "  --max-tick-kb N      refuse more bytes stored per tick, in KiB (default 1024)\n";
}

}  // namespace unisat::cli
