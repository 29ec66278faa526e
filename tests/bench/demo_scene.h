// The scene of the GM-GLMB demo of Vo and Vo's RFS tracking toolbox ("glmb/gms": its
// gen_model.m, gen_truth.m and gen_meas.m), rebuilt from the figures those files state, with
// our own seeded generator. Every figure and where it comes from:
//
//   scans            K = 100, one per second (gen_truth: truth.K = 100; gen_model: T = 1)
//   region           [-1000, 1000]^2 m (gen_model: range_c), shifted here by +1000 m to our
//                    workspace [0, 2000]^2; the sensor sees all of it
//   truth            12 objects, state (x, vx, y, vy), start state, birth scan and death scan
//                    as in gen_truth (kBirths below); they move at exactly constant velocity
//                    (gen_truth propagates "noiseless"), one step before their first scan, and
//                    exist from their birth scan to their death scan inclusive: 3 objects at
//                    scans 1-19, 6 at 20-39, 8 at 40-59, 10 at 60-70, 8 at 71-79, 10 at 80-100
//   detection        P_D = 0.98 for every object (gen_model: P_D; gen_meas: rand <= P_D)
//   measurement      z = (x, y) + N(0, 10^2 I) m (gen_model: H, D = diag(10, 10))
//   clutter          Poisson, mean 30 a scan, uniform over the region (gen_model: lambda_c,
//                    range_c, pdf_c = 1 / 2000^2); detections first, then clutter (gen_meas)
//   survival         P_S = 0.99 (gen_model: P_S)
//   motion model     near-constant velocity with sigma_v = 5 (gen_model: sigma_v, Q =
//                    sigma_v^2 B B'). Our model is the continuous white-noise acceleration
//                    Q = sigma^2 [dt^3/3, dt^2/2; dt^2/2, dt] (motion_model.h): sigma = 5
//                    gives the demo's velocity variance (25) and position-velocity covariance
//                    (12.5), and a position variance of 8.3 m^2 against its 6.25
//   birth            the demo's filter is given four birth places (gen_model: r_birth 0.03,
//                    means (0, 0), (400, -600), (-800, -200), (-200, 800), std 10 m and 10 m/s);
//                    ours is not: adaptive birth from the measurements (the default rule,
//                    adaptive_birth.h, with its lambda_b 0.2 births a scan), r_b 0.03 (the
//                    demo's r_birth), a birth's position std the sensor's 10 m and its velocity
//                    std 10 m/s (the demo's birth std)
//   metric           OSPA per scan with c = 100 m, p = 1 on the positions (plot_results:
//                    ospa_c, ospa_p), and the count error |estimated - true count|
//
// Scan k of the demo is our step t = k - 1. Same seed, same scans.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/rng.h"
#include "engine/models/mission.h"
#include "engine/simulation/sensor_simulator.h"

namespace unisat::bench {

struct DemoScene {
  Mission mission;
  std::vector<Scan> scans;
  std::vector<std::vector<Vec2>> truth;  ///< true positions per step
};

/// One object of the demo's truth: its start state in the demo's frame and order (x, vx, y, vy)
/// and its first and last scan (1-based, inclusive).
struct DemoBirth {
  double x, vx, y, vy;
  int first, last;
};

inline constexpr int kDemoScans = 100;
inline constexpr double kDemoHalfSideM = 1000.0;
inline constexpr double kDemoClutterPerScan = 30.0;

inline const std::vector<DemoBirth>& demo_births() {
  static const std::vector<DemoBirth> b = {
      {0, 0, 0, -10, 1, 70},         {400, -10, -600, 5, 1, 100},    {-800, 20, -200, -5, 1, 70},
      {400, -7, -600, -4, 20, 100},  {400, -2.5, -600, 10, 20, 100}, {0, 7.5, 0, -5, 20, 100},
      {-800, 12, -200, 7, 40, 100},  {-200, 15, 800, -10, 40, 100},  {-800, 3, -200, 15, 60, 100},
      {-200, -3, 800, -15, 60, 100}, {0, -20, 0, -15, 80, 100},      {-200, 15, 800, -5, 80, 100},
  };
  return b;
}

/// The demo filter's four birth places (gen_model: m_birth), in our frame: what the toolbox's
/// filter is told and ours is not, but for `--places given` (its setting, to compare).
inline std::vector<Vec2> demo_birth_places() {
  return {Vec2(kDemoHalfSideM + 0, kDemoHalfSideM + 0), Vec2(kDemoHalfSideM + 400, kDemoHalfSideM - 600),
          Vec2(kDemoHalfSideM - 800, kDemoHalfSideM - 200), Vec2(kDemoHalfSideM - 200, kDemoHalfSideM + 800)};
}

/// The filter's model of the scene (the figures above).
inline Mission demo_mission() {
  Mission m;
  m.name = "glmb-demo";
  m.workspace.width_m = 2.0 * kDemoHalfSideM;
  m.workspace.height_m = 2.0 * kDemoHalfSideM;
  Cluster none;  // the mission format asks for a cluster: one that is certainly empty
  none.name = "none";
  none.spatial = GaussianSpatial{Vec2(kDemoHalfSideM, kDemoHalfSideM), Mat2::Identity() * 100.0};
  none.cardinality = {1.0};
  m.prior.clusters.push_back(none);
  m.motion.model = MotionKind::NearConstantVelocity;
  m.motion.sigma = 5.0;
  m.motion.velocity_sigma = 10.0;
  m.survival = 0.99;
  m.sensor.p_d = 0.98;
  // The whole square in full view: its corners are 1414 m from the centre.
  m.sensor.r_in = 1450.0;
  m.sensor.r_out = 1500.0;
  m.sensor.sigma = 10.0;
  // Our kappa is clutter_rate / (pi r_out^2) (sensor_model.h); the demo's is 30 / 2000^2.
  m.sensor.clutter_rate = kDemoClutterPerScan * std::acos(-1.0) * m.sensor.r_out * m.sensor.r_out /
                          (4.0 * kDemoHalfSideM * kDemoHalfSideM);
  m.birth.r_b = 0.03;
  m.birth.sigma_m = 0.0;
  m.agents[0].start_m = Vec2(kDemoHalfSideM, kDemoHalfSideM);
  m.duration_steps = kDemoScans;
  return m;
}

/// The true positions (our frame) at 1-based scan k.
inline std::vector<Vec2> demo_truth(int k) {
  std::vector<Vec2> out;
  for (const DemoBirth& b : demo_births()) {
    if (k < b.first || k > b.last) continue;
    const double steps =
        k - b.first + 1;  // the demo moves the start state once before its first scan
    out.emplace_back(kDemoHalfSideM + b.x + steps * b.vx, kDemoHalfSideM + b.y + steps * b.vy);
  }
  return out;
}

/// Whether 1-based scan k is an object's first or second scan or the scan after an object's last:
/// where a filter that is told no birth places must err (a birth made from a detection is
/// updated by the object's next one at the earliest, and under clutter its third: see
/// adaptive_birth.h), and where a death is seen one missed detection late: 11 of the 100 scans.
inline bool demo_transition(int k) {
  for (const DemoBirth& b : demo_births())
    if (k == b.first || k == b.first + 1 || k == b.last + 1) return true;
  return false;
}

inline DemoScene demo_scene(std::uint64_t seed) {
  DemoScene out;
  out.mission = demo_mission();
  Rng rng(seed);
  const double sigma = out.mission.sensor.sigma, side = 2.0 * kDemoHalfSideM;
  for (int k = 1; k <= kDemoScans; ++k) {
    Scan s;
    s.t = k - 1;
    s.agent_m = out.mission.agents[0].start_m;
    const auto truth = demo_truth(k);
    for (const Vec2& x : truth) {
      if (rng.uniform() > out.mission.sensor.p_d) continue;
      const double nx = sigma * rng.normal(), ny = sigma * rng.normal();
      s.detections_m.emplace_back(x.x() + nx, x.y() + ny);
    }
    const int n_clutter = sample_poisson(kDemoClutterPerScan, rng);
    for (int c = 0; c < n_clutter; ++c) {
      const double cx = side * rng.uniform(), cy = side * rng.uniform();
      s.detections_m.emplace_back(cx, cy);
    }
    out.truth.push_back(truth);
    out.scans.push_back(std::move(s));
  }
  return out;
}

}  // namespace unisat::bench
