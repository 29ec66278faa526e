// A recorded scene for benchmarks and the demo: truth drawn from the mission's prior, the
// agent on a lawnmower path, scans from the simulated sensor. Same seed, same scans.
#pragma once

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "api/wire/mission_json.h"

#include "engine/models/mission.h"
#include "engine/planning/coverage_path.h"
#include "engine/simulation/ground_truth.h"
#include "engine/simulation/sensor_simulator.h"

namespace unisat::bench {

struct RecordedScene {
  std::vector<Scan> scans;
  std::vector<std::vector<TruthObject>> truth;  ///< per step
};

/// Reads and validates a mission file; on error prints "FILE: /pointer: reason" and
/// returns nothing.
inline std::optional<Mission> load_mission(const char* path) {
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) {
    std::fprintf(stderr, "%s: not valid JSON\n", path);
    return std::nullopt;
  }
  auto parsed = api::mission_from_json(j);
  if (auto* e = std::get_if<ParamError>(&parsed)) {
    std::fprintf(stderr, "%s: %s: %s\n", path, e->field.c_str(), e->reason.c_str());
    return std::nullopt;
  }
  return std::get<Mission>(parsed);
}

inline RecordedScene record_scene(const Mission& m, int steps, std::uint64_t seed) {
  RecordedScene out;
  Rng rng(seed);
  const MotionModel motion(m.motion);
  const SensorModel sensor(m.sensor);
  auto objects = draw_truth(m.prior, motion, m.workspace, rng);
  const auto path = lawnmower_path(m.workspace, m.agents[0].start_m, 160.0, m.agents[0].speed_mps * m.motion.dt, steps);
  for (int t = 0; t < steps; ++t) {
    if (t > 0) move_truth(objects, motion, m.workspace, rng);
    out.truth.push_back(objects);
    out.scans.push_back(simulate_scan(t, path[static_cast<std::size_t>(t)], positions(objects), sensor, rng).scan);
  }
  return out;
}

}  // namespace unisat::bench
