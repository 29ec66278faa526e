#include "engine/belief/belief_init.h"

#include <algorithm>
#include <cmath>

#include "engine/core/log_math.h"

namespace unisat {

BeliefInit initialise_belief(const PopulationPrior& prior, const FilterParams& fp, const MotionModel& motion,
                             Rng& rng) {
  BeliefInit out;
  out.glmb.t = 0;
  out.full_hypotheses = 1.0;
  double kept_joint = 1.0;
  const double vsig = motion.has_velocity() ? motion.params().velocity_sigma : 0.0;
  for (std::size_t c = 0; c < prior.clusters.size(); ++c) {
    const auto& cl = prior.clusters[c];
    // Tracks: labels l_{c,1..N_c} with particle clouds sampled from the cluster density.
    Glmb g;
    g.t = 0;
    for (int i = 1; i <= cl.max_cardinality(); ++i) {
      auto pos = sample_n(cl.spatial, static_cast<std::size_t>(fp.particles), rng);
      ParticleCloud cloud = ParticleCloud::from_positions(pos);
      if (vsig > 0.0)
        for (std::size_t p = 0; p < cloud.size(); ++p) {
          cloud.vx[p] = vsig * rng.normal();
          cloud.vy[p] = vsig * rng.normal();
        }
      g.tracks.push_back(Track{Label::prior(static_cast<int>(c), i), std::make_shared<TrackDensity>(std::move(cloud))});
    }
    // Options: k with rho_c(k) > 0, heaviest first (ties by k), at most H_max of them.
    std::vector<int> ks;
    const auto& rho = cl.cardinality;
    for (std::size_t k = 0; k < rho.size(); ++k)
      if (rho[k] > 0.0) ks.push_back(static_cast<int>(k));
    out.full_hypotheses *= static_cast<double>(ks.size());
    std::stable_sort(ks.begin(), ks.end(), [&](int a, int b) {
      return rho[static_cast<std::size_t>(a)] > rho[static_cast<std::size_t>(b)];
    });
    if (ks.size() > static_cast<std::size_t>(fp.max_hypotheses)) ks.resize(static_cast<std::size_t>(fp.max_hypotheses));
    double kept = 0.0;
    for (int k : ks) {
      Hypothesis h;
      h.log_w = std::log(rho[static_cast<std::size_t>(k)]);
      for (int i = 0; i < k; ++i) h.tracks.push_back(i);
      kept += rho[static_cast<std::size_t>(k)];
      g.hyps.push_back(std::move(h));
    }
    kept_joint *= std::min(1.0, kept);
    g.normalise();
    // A cluster that is certainly empty holds nothing: no factor.
    if (g.hyps.size() == 1 && g.hyps.front().tracks.empty()) continue;
    // Tracks no kept hypothesis uses (labels above the largest kept k) are dropped.
    std::size_t used = 0;
    for (const auto& h : g.hyps) used = std::max(used, h.tracks.size());
    g.tracks.resize(used);
    out.glmb.factors.push_back(std::move(g));
  }
  out.dropped_mass = std::max(0.0, 1.0 - kept_joint);
  return out;
}

}  // namespace unisat
