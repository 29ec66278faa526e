#include "engine/simulation/sensor_simulator.h"

#include <cmath>
#include <numbers>

namespace unisat {

int sample_poisson(double lambda, Rng& rng) {
  if (lambda <= 0.0) return 0;
  if (lambda > 500.0) {
    // Normal approximation keeps the loop bounded for absurd rates.
    const double x = std::round(lambda + std::sqrt(lambda) * rng.normal());
    return x < 0.0 ? 0 : static_cast<int>(x);
  }
  const double L = std::exp(-lambda);
  int k = 0;
  double p = rng.uniform();
  while (p > L) {
    ++k;
    p *= rng.uniform();
  }
  return k;
}

SimulatedScan simulate_scan(int t, const Vec2& agent_m, const std::vector<Vec2>& objects_m,
                            const SensorModel& sensor, Rng& rng) {
  SimulatedScan out;
  out.scan.t = t;
  out.scan.agent_m = agent_m;
  const double sigma = sensor.params().sigma;
  for (std::size_t i = 0; i < objects_m.size(); ++i) {
    const Vec2& x = objects_m[i];
    const double pd = sensor.p_d(agent_m, x.x(), x.y());
    if (rng.uniform() >= pd) continue;
    const double nx = sigma * rng.normal(), ny = sigma * rng.normal();
    out.scan.detections_m.emplace_back(x.x() + nx, x.y() + ny);
    out.source.push_back(static_cast<int>(i));
  }
  const int n_clutter = sample_poisson(sensor.params().clutter_rate, rng);
  const double R = sensor.params().r_out;
  for (int k = 0; k < n_clutter; ++k) {
    // Uniform over the disc: radius sqrt(u) R, angle uniform.
    const double rad = R * std::sqrt(rng.uniform());
    const double ang = 2.0 * std::numbers::pi * rng.uniform();
    out.scan.detections_m.emplace_back(agent_m.x() + rad * std::cos(ang), agent_m.y() + rad * std::sin(ang));
    out.source.push_back(-1);
  }
  return out;
}

}  // namespace unisat
