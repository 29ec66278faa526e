// A cluttered scene for the filter benchmark: what a camera or radar in live mode gives. The
// sensor covers the whole 2 km square (P_D 0.98 up to 1450 m from its centre), false
// detections fall uniformly over its disc, and a fixed number of objects is in view at any
// time, each moving at near-constant velocity for a lifetime of 60 to 200 steps and replaced
// by a new one where it ends. No prior: every object enters by adaptive birth. Same seed,
// same scans.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/rng.h"
#include "engine/models/mission.h"
#include "engine/simulation/sensor_simulator.h"

namespace unisat::bench {

struct ClutterScene {
  Mission mission;
  std::vector<Scan> scans;
  std::vector<int> alive;  ///< true objects per step
};

inline Mission clutter_mission(double clutter_rate) {
  Mission m;
  m.name = "cluttered";
  m.workspace.width_m = 2000.0;
  m.workspace.height_m = 2000.0;
  Cluster none;  // the mission format asks for a cluster: one that is certainly empty
  none.name = "none";
  none.spatial = GaussianSpatial{Vec2(1000, 1000), Mat2::Identity() * 100.0};
  none.cardinality = {1.0};
  m.prior.clusters.push_back(none);
  m.motion.model = MotionKind::NearConstantVelocity;
  m.motion.sigma = 0.5;
  m.motion.velocity_sigma = 3.0;
  m.survival = 0.99;
  m.sensor.p_d = 0.98;
  m.sensor.r_in = 1450.0;
  m.sensor.r_out = 1500.0;
  m.sensor.sigma = 5.0;
  m.sensor.clutter_rate = std::max(clutter_rate, 1e-6);  // the model needs kappa > 0; "0" draws none
  m.agents[0].start_m = Vec2(1000, 1000);
  return m;
}

inline ClutterScene clutter_scene(int objects, double clutter_rate, int steps, std::uint64_t seed) {
  ClutterScene out;
  out.mission = clutter_mission(clutter_rate);
  Rng rng(seed);
  const SensorModel sensor(out.mission.sensor);
  struct Obj {
    Vec2 p, v;
    int left;  // steps to live
  };
  auto spawn = [&](int max_age) {
    Obj o;
    o.p = Vec2(rng.uniform(200.0, 1800.0), rng.uniform(200.0, 1800.0));
    o.v = Vec2(3.0 * rng.normal(), 3.0 * rng.normal());
    o.left = 60 + static_cast<int>(rng.below(141));
    o.left = std::min(o.left, max_age);
    return o;
  };
  std::vector<Obj> objs;
  for (int i = 0; i < objects; ++i) objs.push_back(spawn(60 + static_cast<int>(rng.below(141))));
  const Vec2 agent(1000, 1000);
  for (int t = 0; t < steps; ++t) {
    std::vector<Vec2> pos;
    for (auto& o : objs) {
      if (t > 0) {
        o.v += Vec2(0.5 * rng.normal(), 0.5 * rng.normal());
        o.p += o.v;
        if (--o.left <= 0 || o.p.x() < 0 || o.p.x() > 2000 || o.p.y() < 0 || o.p.y() > 2000) o = spawn(1 << 30);
      }
      pos.push_back(o.p);
    }
    out.alive.push_back(static_cast<int>(pos.size()));
    out.scans.push_back(simulate_scan(t, agent, pos, sensor, rng).scan);
  }
  return out;
}

}  // namespace unisat::bench
