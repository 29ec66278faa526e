#include "engine/simulation/scenario.h"

#include <algorithm>
#include <cmath>

namespace unisat {

Validation RandomClusters::validate(const Workspace& ws) const {
  if (min_clusters < 1 || max_clusters < min_clusters || max_clusters > 100)
    return ParamError{"/max_clusters", "needs 1 <= min_clusters <= max_clusters <= 100"};
  const Workspace::Bounds b = ws.bounds();
  if (!is_finite(buffer_m) || buffer_m < 0 || 2 * buffer_m >= std::min(b.x_max - b.x_min, b.y_max - b.y_min))
    return ParamError{"/buffer", "must be >= 0 and leave room inside the workspace"};
  if (!is_finite(min_sigma_m) || min_sigma_m <= 0 || !is_finite(max_sigma_m) || max_sigma_m < min_sigma_m)
    return ParamError{"/max_sigma", "needs 0 < min_sigma <= max_sigma"};
  if (!is_finite(max_correlation) || max_correlation < 0 || max_correlation >= 1)
    return ParamError{"/max_correlation", "must be in [0, 1)"};
  if (max_cardinality < 1 || max_cardinality > 50) return ParamError{"/max_cardinality", "must be in 1..50"};
  return std::nullopt;
}

PopulationPrior RandomClusters::draw(const Workspace& ws, Rng& rng) const {
  PopulationPrior p;
  const int n = min_clusters + static_cast<int>(rng.below(static_cast<std::uint64_t>(max_clusters - min_clusters + 1)));
  for (int c = 0; c < n; ++c) {
    Cluster cl;
    cl.name = "random-" + std::to_string(c);
    GaussianSpatial g;
    g.mean_m = ws.sample_uniform(rng, buffer_m);
    const double sx = rng.uniform(min_sigma_m, max_sigma_m), sy = rng.uniform(min_sigma_m, max_sigma_m);
    const double rho = rng.uniform(-max_correlation, max_correlation);
    g.cov_m2 << sx * sx, rho * sx * sy, rho * sx * sy, sy * sy;
    cl.spatial = g;
    cl.cardinality.resize(static_cast<std::size_t>(max_cardinality + 1));
    double total = 0.0;
    for (double& w : cl.cardinality) total += (w = rng.uniform());
    for (double& w : cl.cardinality) w /= total;
    p.clusters.push_back(std::move(cl));
  }
  return p;
}

Validation Scenario::validate() const {
  if (auto e = mission.validate()) return e;
  if (auto e = truth.validate()) return e->prefixed("/truth");
  if (truth_motion) {
    if (auto e = truth_motion->validate()) return e->prefixed("/truth/motion");
    if (truth_motion->dt != mission.motion.dt)
      return ParamError{"/truth/motion/dt", "must equal the mission's motion dt (a step of the world is a step of the filter)"};
  }
  if (truth_survival && (!is_finite(*truth_survival) || *truth_survival <= 0.0 || *truth_survival > 1.0))
    return ParamError{"/truth/survival", "must be in (0, 1]"};
  if (random_clusters)
    if (auto e = random_clusters->validate(mission.workspace)) return e->prefixed("/random_clusters");
  return std::nullopt;
}

bool Scenario::mismatched_world() const {
  const MotionParams& w = world_motion();
  const MotionParams& m = mission.motion;
  return w.model != m.model || w.sigma != m.sigma || w.dt != m.dt || w.velocity_sigma != m.velocity_sigma ||
         world_survival() != mission.survival || mission.prior_survival != mission.survival;
}

Scenario with_team(Scenario s, int n) {
  if (n <= 1) return s;
  const AgentParams lead = s.mission.agents.front();
  s.mission.agents.assign(static_cast<std::size_t>(n), lead);
  for (int i = 0; i < n; ++i) s.mission.agents[static_cast<std::size_t>(i)].name = std::string("uav").append(std::to_string(i + 1));
  s.name.append("/").append(std::to_string(n)).append(" agents");
  return s;
}

}  // namespace unisat
