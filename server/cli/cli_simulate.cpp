#include "server/cli/cli_simulate.h"

#include <spdlog/spdlog.h>

#include <cstdio>

#include "api/wire/scenario_json.h"
#include "api/wire/simulation_json.h"
#include "server/cli/budget_flags.h"
#include "server/cli/cli_args.h"

namespace unisat::cli {
namespace {

constexpr const char* kUsage =
    "usage: unisat simulate --scenario FILE|NAME --planner unisat|multiobjective|multiobjective-informed|lawnmower|random --seed N\n"
    "                       [--steps T] [--ospa-tracks found|all]\n"
    "  Simulates one mission: one JSON line per step (agent, action, candidates with values,\n"
    "  estimates, OSPA(2)), then {\"summary\": {...}}. NAME is one of the built-in scenarios:\n"
    "  base, bimodal, high-variance, overestimate, underestimate, random (objects that drift\n"
    "  slowly) and base-walking ... random-walking (the same six, objects that walk).\n"
    "  A definition over the cost budget is refused (exit 2) as the server refuses it:\n"
    "  [--max-particles N] [--max-hypotheses N] [--max-plan-work N] [--max-tick-kb N] (docs/operations.md)";

int fail(const std::string& msg) { return usage_error("simulate", kUsage, msg); }

void print_line(const nlohmann::json& j) {
  const std::string s = j.dump();
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
}

}  // namespace

int run_simulate(const std::vector<std::string>& argv) {
  std::string err;
  std::set<std::string> with_value{"--scenario", "--planner", "--seed", "--steps", "--ospa-tracks"};
  with_value.insert(budget_flags().begin(), budget_flags().end());
  auto args = parse_args(argv, with_value, {"--help"}, err);
  if (!args) return fail(err);
  if (args->has("--help")) {
    std::printf("%s\n", kUsage);
    return 0;
  }
  const auto scen = args->get("--scenario");
  if (!scen) return fail("--scenario is required");
  SimulationSetup setup;
  setup.planner = args->get("--planner").value_or("unisat");
  if (auto e = read_seed(*args, setup.seed)) return fail(*e);
  const std::string tracks = args->get("--ospa-tracks").value_or("all");
  if (tracks != "found" && tracks != "all") return fail("--ospa-tracks must be found or all, got '" + tracks + "'");
  setup.ospa_tracks = tracks == "all" ? OspaTracks::All : OspaTracks::Found;
  auto loaded = api::load_scenario(*scen);
  if (auto* e = std::get_if<std::string>(&loaded)) return fail(*e);
  setup.scenario = std::get<Scenario>(loaded);
  if (auto s = args->get("--steps")) {
    auto v = parse_seed(*s);
    if (!v || *v < 1 || *v > 1000000) return fail("--steps must be an integer in 1..1000000, got '" + *s + "'");
    setup.scenario.mission.duration_steps = static_cast<int>(*v);
  }
  if (auto e = setup.validate()) return fail(*scen + ": " + e->field + ": " + e->reason);
  CostBudget budget;
  if (auto e = read_budget(*args, budget)) return fail(*e);
  const MissionCost cost = mission_cost(setup.scenario, setup.planner, setup.planner_params, 0);
  if (auto e = check_cost(cost, setup.scenario, setup.planner_params, budget))
    return fail(*scen + ": " + e->field + ": " + e->reason);

  Simulation sim(setup);
  spdlog::info("simulate: scenario '{}', planner {}, seed {}, {} steps, {} true objects", setup.scenario.name,
               setup.planner, setup.seed, setup.scenario.mission.duration_steps, sim.summary().truth);
  while (!sim.done()) print_line(api::step_json(sim.step(), sim.agent_models()));
  print_line(api::summary_json(sim.summary()));
  std::fflush(stdout);
  return 0;
}

}  // namespace unisat::cli
