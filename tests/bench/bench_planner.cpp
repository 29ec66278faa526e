// Planning and mission benchmarks: one planning step on base-config beliefs along a recorded
// scene, on one thread and on all cores (unisat: the 13 straight candidates and the goals over
// the common horizon; unisat-paper: 13 candidates, 4 sample points; the baseline); and the
// wall time of full simulated missions, flown by one, two and three aircraft.
//
// usage: bench_planner MISSION.json REPORT.json
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <thread>

#include "api/wire/mission_json.h"
#include "engine/simulation/simulation.h"
#include "scene.h"

using namespace unisat;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_planner MISSION.json REPORT.json\n");
    return 2;
  }
  const auto loaded = bench::load_mission(argv[1]);
  if (!loaded) return 2;
  const Mission m = *loaded;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nlohmann::json report;

  // Planning steps on the beliefs of a 500-step recorded scene, every 10 steps.
  const auto scene = bench::record_scene(m, 500, 3);
  GlmbFilter f(m, 3);
  std::map<std::string, std::vector<double>> times;
  for (const Scan& s : scene.scans) {
    if (f.step(s)) return 1;
    if (s.t % 10 != 0) continue;
    const Lmb lmb = to_lmb(f.belief());
    const auto est = estimate(f.belief(), lmb);
    PlanRequest req;
    req.t = s.t;
    req.agent_m = s.agent_m;
    req.lmb = &lmb;
    req.estimates = &est;
    for (const char* name : {"unisat", "unisat-paper", "multiobjective"})
      for (int threads : {1, cores}) {
        PlannerParams pp;
        pp.threads = threads;
        auto p = make_planner(name, m, pp, 1);
        const auto t0 = std::chrono::steady_clock::now();
        const PlanResult r = p->plan(req, nullptr);
        times[std::string(name) + "/" + std::to_string(threads)].push_back(ms_since(t0));
        if (r.candidates.size() < 13) return 1;
      }
  }
  std::printf("%-28s %12s %12s\n", "planning step", "median ms", "max ms");
  for (const auto& [k, v] : times) {
    std::printf("%-28s %12.3f %12.3f\n", k.c_str(), median(v), *std::max_element(v.begin(), v.end()));
    report["plan_step"][k] = {{"median_ms", median(v)}, {"max_ms", *std::max_element(v.begin(), v.end())}, {"samples", v.size()}};
  }

  // Full 500-step simulated missions, base config, planner threads = all cores, flown by a team
  // of 1, 2 and 3 aircraft (issue 23's bar: a two-agent mission under 1 s).
  std::printf("%-28s %12s %12s %12s %12s %12s\n", "full mission (500 steps)", "median s", "max s", "plan rounds",
              "filter ms", "plan ms");
  for (int team : {1, 2, 3})
    for (const char* name : {"unisat", "unisat-paper", "multiobjective"}) {
      std::vector<double> secs;
      double rounds = 0, plans = 0, filter_s = 0, plan_s = 0, steps = 0;
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        SimulationSetup su;
        su.scenario.name = "base";
        su.scenario.mission = m;
        su.scenario.truth = m.prior;
        su.scenario = with_team(su.scenario, team);
        su.planner = name;
        su.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        Simulation sim(su);
        while (!sim.done()) {
          sim.step();
          const EngineStep& es = sim.engine_step();
          filter_s += es.filter_seconds;
          ++steps;
          if (es.replanned) {
            rounds += es.plan_rounds;
            plan_s += es.plan_seconds;
            ++plans;
          }
        }
        secs.push_back(ms_since(t0) / 1000.0);
      }
      const std::string key = std::string(name) + (team > 1 ? "/" + std::to_string(team) + " agents" : "");
      const double mean_rounds = plans > 0 ? rounds / plans : 0.0;
      const double filter_ms = steps > 0 ? 1e3 * filter_s / steps : 0.0, plan_ms = plans > 0 ? 1e3 * plan_s / plans : 0.0;
      std::printf("%-28s %12.3f %12.3f %12.2f %12.3f %12.3f\n", key.c_str(), median(secs),
                  *std::max_element(secs.begin(), secs.end()), mean_rounds, filter_ms, plan_ms);
      report["mission"][key] = {{"median_s", median(secs)},
                                {"max_s", *std::max_element(secs.begin(), secs.end())},
                                {"runs", 5},
                                {"agents", team},
                                {"mean_plan_rounds", mean_rounds},
                                {"filter_ms_per_step", filter_ms},
                                {"plan_ms_per_plan", plan_ms}};
    }
  report["cores"] = cores;
  std::ofstream(argv[2]) << report.dump(2) << "\n";
  return 0;
}
