// Definitions for the cost budget's tests (test_mission_cost, test_tick_watchdog): the
// hostile ones of issue 20, one over budget only on its stored bytes, and ones just under.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace unisat::test {

inline nlohmann::json base_definition() {
  std::ifstream f(std::string(UNISAT_SOURCE_DIR) + "/data/missions/base.json");
  nlohmann::json m = nlohmann::json::parse(f);
  m["source"] = "simulated";
  m["speed"] = 0;
  m["seed"] = 5;
  return m;
}

/// `clusters` clusters of exactly `objects` objects each (cardinality [0, ..., 0, 1]) on a
/// 10 x 10 grid of the base workspace.
inline nlohmann::json many_objects(int clusters, int objects, int particles) {
  nlohmann::json m = base_definition();
  m["clusters"] = nlohmann::json::array();
  for (int c = 0; c < clusters; ++c) {
    std::vector<double> rho(static_cast<std::size_t>(objects) + 1, 0.0);
    rho.back() = 1.0;
    m["clusters"].push_back({{"spatial",
                              {{"type", "gaussian"},
                               {"mean", {60.0 + 110.0 * (c % 10), 60.0 + 110.0 * (c / 10 % 10)}},
                               {"cov", {{400.0, 0.0}, {0.0, 400.0}}}}},
                             {"cardinality", rho}});
  }
  m["filter"]["particles"] = particles;
  return m;
}

/// Issue 20's first: 100 clusters of 200 objects, 100 000 particles per label (2e9 particles).
inline nlohmann::json hostile_particles() { return many_objects(100, 200, 100000); }

/// Issue 20's second: the base scenario with 360 headings, a 10 000-step horizon sampled at
/// every step.
inline nlohmann::json hostile_plan() {
  nlohmann::json m = base_definition();
  m["agent"]["headings"] = 360;
  m["planner_params"] = {{"horizon", 10000}, {"sample_interval", 1}};
  return m;
}

/// Over the default budget only on the bytes a tick stores: 1000 labels of 256 particles
/// (their stored samples are 3 MB a tick), within the particle, hypothesis and plan budgets.
inline nlohmann::json hostile_bytes() { return many_objects(10, 100, 256); }

}  // namespace unisat::test
