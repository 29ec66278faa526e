#include "server/cli/cli_bench.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <unistd.h>

#include "api/wire/mission_request.h"
#include "api/wire/scenario_json.h"
#include "api/wire/simulation_json.h"
#include "server/cli/budget_flags.h"
#include "server/cli/cli_args.h"
#include "server/cli/svg_plot.h"

namespace unisat::cli {
namespace {

constexpr const char* kUsage =
    "usage: unisat bench --scenario FILE|NAME... --planners unisat,multiobjective --runs N --seed S\n"
    "                    [--jobs J] [--shard i/n] [--steps T] [--ospa-tracks found|all]\n"
    "                    [--smc-entropy weights|histogram] [--planner-params JSON] [--team 1,2,3]\n"
    "                    [--out results.json] [--svg plot.svg]\n"
    "       unisat bench merge SHARD.json... --out results.json [--svg plot.svg]\n"
    "  Runs the Monte Carlo study: run r of every scenario uses seed S + r for every planner (the\n"
    "  same world for each planner). Prints the table of mean final OSPA(2) with its 95%\n"
    "  confidence margin; --out writes the JSON results (aggregates and every run), --svg the plot\n"
    "  of mean OSPA(2) over time. --shard i/n keeps the runs with r % n == i; `bench merge` joins\n"
    "  shards into the same result as one run. --ospa-tracks: OSPA(2) on every estimated track\n"
    "  (default; SMC tracks of expected objects included) or on the found (GM) tracks only; the\n"
    "  table and the results give both metrics' final values either way. --smc-entropy sets every\n"
    "  scenario's filter.smc_entropy (the SMC entropy estimator of UniSaT's belief and reward);\n"
    "  --planner-params '{\"horizon\": 80}' sets planner parameters as a mission's planner_params.\n"
    "  --team 1,2,3 flies every scenario by teams of those sizes (the scenario's agent and copies\n"
    "  of it, one belief: engine/simulation/scenario.h with_team), the same worlds and seeds, each\n"
    "  team size a scenario of its own (\"base/2 agents\").\n"
    "  Every scenario and planner is checked against the cost budget first, as the server checks\n"
    "  a mission: [--max-particles N] [--max-hypotheses N] [--max-plan-work N] [--max-tick-kb N].";

int fail(const std::string& msg) { return usage_error("bench", kUsage, msg); }

struct Config {
  std::vector<std::string> scenario_args;
  std::vector<std::string> planners;
  int runs = 0;
  std::uint64_t seed = 0;
  CostBudget budget;
  int jobs = 0;
  int shard_i = 0, shard_n = 1;
  int steps = 0;  // 0: the scenario's duration
  OspaTracks ospa_tracks = OspaTracks::All;
  std::optional<SmcEntropy> smc_entropy;
  PlannerParams planner_params;
  nlohmann::json planner_params_json;
  std::string out, svg;
  std::vector<int> teams{1};
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::optional<int> parse_int(const std::string& s, int lo, int hi) {
  auto v = parse_seed(s);
  if (!v || *v < static_cast<unsigned long long>(lo) || *v > static_cast<unsigned long long>(hi)) return std::nullopt;
  return static_cast<int>(*v);
}

nlohmann::json results_json(const std::vector<Aggregate>& aggs, const std::vector<RunResult>& runs,
                            const nlohmann::json& config) {
  nlohmann::json r = nlohmann::json::array(), d = nlohmann::json::array();
  for (const auto& a : aggs) r.push_back(api::aggregate_json(a));
  for (const auto& x : runs) d.push_back(api::run_result_json(x));
  return {{"results", std::move(r)}, {"runs", std::move(d)}, {"config", config}};
}

/// "t (n)" of a P(all found) threshold: the mean first time over the n runs that reached it.
std::string reached(double mean, int n) {
  if (n == 0) return "not reached";
  char b[48];
  std::snprintf(b, sizeof b, "%.0f (%d)", mean, n);
  return b;
}

void print_table(const std::vector<Aggregate>& aggs) {
  std::printf("%-24s %-24s %5s   %-16s %-16s %-16s %6s %6s %6s  %-14s %-14s %-16s %-16s\n", "scenario", "planner", "runs",
              "final OSPA(2) (m)", "all tracks", "found tracks", "found", "truth", "stay", "P(all)>=.9 t", "P(all)>=.95 t",
              ".95 t censored", "P(all) at T");
  for (const auto& a : aggs)
    std::printf("%-24s %-24s %5d   %6.2f +- %-6.2f  %6.2f +- %-6.2f  %6.2f +- %-6.2f  %6.2f %6.2f %6.3f  %-14s %-14s %5.1f +- %-6.1f  %5.3f +- %-5.3f\n",
                a.scenario.c_str(), a.planner.c_str(), a.runs, a.ospa2_final_mean, a.ospa2_final_ci95,
                a.ospa2_all_final_mean, a.ospa2_all_final_ci95, a.ospa2_found_final_mean, a.ospa2_found_final_ci95,
                a.found_mean, a.truth_mean, a.stay_fraction_mean, reached(a.t_all_found_90_mean, a.reached_90).c_str(),
                reached(a.t_all_found_95_mean, a.reached_95).c_str(), a.t_all_found_95_censored_mean,
                a.t_all_found_95_censored_ci95, a.p_all_found_final_mean, a.p_all_found_final_ci95);
  std::fflush(stdout);
}

int write_outputs(const std::vector<Aggregate>& aggs, const std::vector<RunResult>& runs, const nlohmann::json& config,
                  const std::string& out, const std::string& svg, double cutoff) {
  if (!out.empty()) {
    std::ofstream f(out);
    if (!f) return fail("cannot write '" + out + "'");
    f << results_json(aggs, runs, config).dump() << "\n";
  }
  if (!svg.empty()) {
    std::ofstream f(svg);
    if (!f) return fail("cannot write '" + svg + "'");
    f << ospa2_svg(aggs, cutoff);
  }
  return 0;
}

std::vector<std::string> names_of(const std::vector<RunResult>& runs, bool planner) {
  std::vector<std::string> out;
  for (const auto& r : runs) {
    const std::string& n = planner ? r.planner : r.scenario;
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  return out;
}

int run_merge(const std::vector<std::string>& argv) {
  std::vector<std::string> inputs;
  std::string out, svg;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] == "--out" || argv[i] == "--svg") {
      if (i + 1 >= argv.size()) return fail(argv[i] + " needs a value");
      (argv[i] == "--out" ? out : svg) = argv[i + 1];
      ++i;
    } else if (argv[i].rfind("--", 0) == 0) {
      return fail("unknown argument '" + argv[i] + "'");
    } else {
      inputs.push_back(argv[i]);
    }
  }
  if (inputs.empty()) return fail("bench merge needs at least one shard file");
  std::vector<RunResult> runs;
  nlohmann::json config;
  std::set<std::tuple<std::string, std::string, int>> seen;
  for (const auto& path : inputs) {
    std::ifstream f(path);
    if (!f) return fail("cannot open '" + path + "'");
    const auto j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("runs") || !j["runs"].is_array() || !j.contains("config"))
      return fail(path + ": not a bench results file");
    nlohmann::json c = j["config"];
    c.erase("shard");
    if (config.is_null()) {
      config = c;
    } else if (config != c) {
      return fail(path + ": /config: differs from the first shard's (scenarios, planners, runs, seed, steps)");
    }
    for (std::size_t k = 0; k < j["runs"].size(); ++k) {
      auto r = api::run_result_from_json(j["runs"][k]);
      if (auto* e = std::get_if<ParamError>(&r)) return fail(path + ": /runs/" + std::to_string(k) + ": " + e->reason);
      auto& rr = std::get<RunResult>(r);
      if (!seen.insert({rr.scenario, rr.planner, rr.run}).second)
        return fail(path + ": /runs/" + std::to_string(k) + ": run " + std::to_string(rr.run) + " of " + rr.scenario +
                    "/" + rr.planner + " is in two shards");
      runs.push_back(std::move(rr));
    }
  }
  const auto aggs = aggregate_runs(runs, config.value("scenarios", names_of(runs, false)),
                                   config.value("planners", names_of(runs, true)));
  print_table(aggs);
  return write_outputs(aggs, runs, config, out, svg, 50.0);
}

}  // namespace

int run_bench(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "merge") return run_merge({argv.begin() + 1, argv.end()});
  Config cfg;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& f = argv[i];
    if (f == "--help") {
      std::printf("%s\n", kUsage);
      return 0;
    }
    if (f == "--scenario") {
      while (i + 1 < argv.size() && argv[i + 1].rfind("--", 0) != 0) cfg.scenario_args.push_back(argv[++i]);
      continue;
    }
    if (i + 1 >= argv.size()) return fail(f + " needs a value");
    const std::string& v = argv[++i];
    if (f == "--planners") {
      cfg.planners = split(v, ',');
    } else if (f == "--runs") {
      auto n = parse_int(v, 1, 100000);
      if (!n) return fail("--runs must be an integer in 1..100000, got '" + v + "'");
      cfg.runs = *n;
    } else if (f == "--seed") {
      auto s = parse_seed(v);
      if (!s) return fail("--seed must be a non-negative integer, got '" + v + "'");
      cfg.seed = *s;
    } else if (f == "--jobs") {
      auto n = parse_int(v, 1, 256);
      if (!n) return fail("--jobs must be an integer in 1..256, got '" + v + "'");
      cfg.jobs = *n;
    } else if (f == "--steps") {
      auto n = parse_int(v, 1, 1000000);
      if (!n) return fail("--steps must be an integer in 1..1000000, got '" + v + "'");
      cfg.steps = *n;
    } else if (f == "--shard") {
      const auto parts = split(v, '/');
      std::optional<int> a, b;
      if (parts.size() == 2) {
        a = parse_int(parts[0], 0, 100000);
        b = parse_int(parts[1], 1, 100000);
      }
      if (!a || !b || *a >= *b) return fail("--shard must be i/n with 0 <= i < n, got '" + v + "'");
      cfg.shard_i = *a;
      cfg.shard_n = *b;
    } else if (f == "--ospa-tracks") {
      if (v != "found" && v != "all") return fail("--ospa-tracks must be found or all, got '" + v + "'");
      cfg.ospa_tracks = v == "all" ? OspaTracks::All : OspaTracks::Found;
    } else if (f == "--smc-entropy") {
      if (v != "weights" && v != "histogram") return fail("--smc-entropy must be weights or histogram, got '" + v + "'");
      cfg.smc_entropy = v == "weights" ? SmcEntropy::Weights : SmcEntropy::Histogram;
    } else if (f == "--planner-params") {
      const auto j = nlohmann::json::parse(v, nullptr, false);
      if (j.is_discarded()) return fail("--planner-params: not valid JSON");
      auto pp = api::planner_params_from_json(j, "");
      if (auto* e = std::get_if<ParamError>(&pp)) return fail("--planner-params: " + e->field + ": " + e->reason);
      cfg.planner_params = std::get<PlannerParams>(pp);
      cfg.planner_params_json = j;
    } else if (budget_flags().count(f)) {
      Args one;
      one.values[f] = v;
      if (auto e = read_budget(one, cfg.budget)) return fail(*e);
    } else if (f == "--team") {
      cfg.teams.clear();
      for (const auto& part : split(v, ',')) {
        auto n = parse_int(part, 1, Mission::kMaxAgents);
        if (!n) return fail("--team must be team sizes in 1.." + std::to_string(Mission::kMaxAgents) + ", got '" + v + "'");
        if (std::find(cfg.teams.begin(), cfg.teams.end(), *n) != cfg.teams.end())
          return fail("--team: " + part + " is given twice");
        cfg.teams.push_back(*n);
      }
    } else if (f == "--out") {
      cfg.out = v;
    } else if (f == "--svg") {
      cfg.svg = v;
    } else {
      return fail("unknown argument '" + f + "'");
    }
  }
  if (cfg.scenario_args.empty()) return fail("--scenario needs at least one scenario");
  if (cfg.planners.empty()) cfg.planners = {"unisat", "multiobjective"};
  if (cfg.runs == 0) return fail("--runs is required");
  for (const auto& p : cfg.planners)
    if (std::find(planner_names().begin(), planner_names().end(), p) == planner_names().end())
      return fail("--planners: unknown planner '" + p + "' (" + planner_names_text() + ")");

  std::vector<Scenario> scenarios;
  std::vector<std::string> scenario_names;
  for (const auto& s : cfg.scenario_args) {
    auto loaded = api::load_scenario(s);
    if (auto* e = std::get_if<std::string>(&loaded)) return fail(*e);
    Scenario sc = std::get<Scenario>(loaded);
    if (cfg.steps > 0) sc.mission.duration_steps = cfg.steps;
    if (cfg.smc_entropy) sc.mission.filter.smc_entropy = *cfg.smc_entropy;
    if (std::find(scenario_names.begin(), scenario_names.end(), sc.name) != scenario_names.end())
      return fail("--scenario: '" + sc.name + "' is given twice");
    for (int team : cfg.teams) {
      Scenario flown = with_team(sc, team);
      scenario_names.push_back(flown.name);
      scenarios.push_back(std::move(flown));
    }
  }

  struct Task {
    std::size_t scenario;
    std::string planner;
    int run;
  };
  std::vector<Task> tasks;
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (int r = 0; r < cfg.runs; ++r)
      if (r % cfg.shard_n == cfg.shard_i)
        for (const auto& p : cfg.planners) tasks.push_back({s, p, r});

  // Every scenario is checked before any run starts (the planners were checked above).
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    SimulationSetup su;
    su.scenario = scenarios[s];
    su.planner = cfg.planners.front();
    su.planner_params = cfg.planner_params;
    if (auto e = su.validate()) return fail(scenario_names[s] + ": " + e->field + ": " + e->reason);
    for (const auto& p : cfg.planners) {
      const MissionCost cost = mission_cost(su.scenario, p, su.planner_params, 0);
      if (auto e = check_cost(cost, su.scenario, su.planner_params, cfg.budget))
        return fail(scenario_names[s] + " (" + p + "): " + e->field + ": " + e->reason);
    }
  }

  std::vector<RunResult> results(tasks.size());
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex progress_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t k = next++; k < tasks.size(); k = next++) {
      const Task& t = tasks[k];
      SimulationSetup su;
      su.scenario = scenarios[t.scenario];
      su.planner = t.planner;
      su.seed = cfg.seed + static_cast<std::uint64_t>(t.run);
      su.planner_params = cfg.planner_params;
      su.planner_params.threads = 1;  // runs are the parallel unit here
      su.ospa_tracks = cfg.ospa_tracks;
      const auto r0 = std::chrono::steady_clock::now();
      Simulation sim(su);
      while (!sim.done()) sim.step();
      const SimulationSummary sm = sim.summary();
      RunResult& rr = results[k];
      rr.scenario = scenario_names[t.scenario];
      rr.planner = t.planner;
      rr.run = t.run;
      rr.seed = su.seed;
      rr.ospa2_final = sm.ospa2_final;
      rr.ospa2_mean = sm.ospa2_mean;
      rr.ospa2_all_final = sm.ospa2_all_final;
      rr.ospa2_found_final = sm.ospa2_found_final;
      rr.plans = sm.plans;
      rr.stay_fraction = sm.stay_fraction;
      rr.t_all_found_90 = sm.t_all_found_90;
      rr.t_all_found_95 = sm.t_all_found_95;
      rr.p_all_found_final = sm.p_all_found_final;
      rr.found = sm.found;
      rr.truth = sm.truth;
      rr.ospa2_curve = sm.ospa2_curve;
      rr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
      const std::size_t done = ++finished;
      std::lock_guard<std::mutex> lock(progress_mutex);
      const int width = 30;
      const int filled = static_cast<int>(width * done / tasks.size());
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // On a terminal the bar redraws in place; in a log, one line per tenth of the study.
      const bool tty = ::isatty(::fileno(stderr)) != 0;
      const bool tenth = (10 * done / tasks.size()) != (10 * (done - 1) / tasks.size());
      if (tty || tenth || done == tasks.size())
        std::fprintf(stderr, "%sbench [%s%s] %zu/%zu runs, %.0f s%s", tty ? "\r" : "",
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, tasks.size(), el,
                     tty ? "" : "\n");
      if (tty && done == tasks.size()) std::fputc('\n', stderr);
    }
  };
  const int jobs = cfg.jobs > 0 ? cfg.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  {
    std::vector<std::jthread> pool;
    for (int j = 0; j < std::min<int>(jobs, static_cast<int>(tasks.size())); ++j) pool.emplace_back(worker);
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("bench: {} runs in {:.1f} s with {} jobs", tasks.size(), elapsed, jobs);

  const auto aggs = aggregate_runs(results, scenario_names, cfg.planners);
  print_table(aggs);
  nlohmann::json config{{"scenarios", scenario_names}, {"planners", cfg.planners}, {"runs", cfg.runs},
                        {"seed", cfg.seed},           {"steps", cfg.steps},
                        {"ospa_tracks", cfg.ospa_tracks == OspaTracks::All ? "all" : "found"}};
  if (!cfg.planner_params_json.is_null()) config["planner_params"] = cfg.planner_params_json;
  if (cfg.smc_entropy) config["smc_entropy"] = *cfg.smc_entropy == SmcEntropy::Weights ? "weights" : "histogram";
  if (cfg.shard_n > 1) config["shard"] = std::to_string(cfg.shard_i) + "/" + std::to_string(cfg.shard_n);
  return write_outputs(aggs, results, config, cfg.out, cfg.svg, 50.0);
}

}  // namespace unisat::cli
