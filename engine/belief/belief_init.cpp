#include "engine/belief/belief_init.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>

#include "engine/core/log_math.h"

namespace unisat {
namespace {

struct Option {
  int k;         // labels of the cluster in the hypothesis
  double log_w;  // log rho_c(k)
};

struct Node {
  double log_w;
  std::vector<int> idx;  // per cluster: index into its options sorted by weight
  bool operator<(const Node& o) const {
    if (log_w != o.log_w) return log_w < o.log_w;
    return idx > o.idx;  // deterministic tie-break
  }
};

}  // namespace

BeliefInit initialise_belief(const PopulationPrior& prior, const FilterParams& fp,
                             const MotionModel& motion, Rng& rng) {
  BeliefInit out;
  Glmb& g = out.glmb;
  g.t = 0;

  // Tracks: labels l_{c,1..N_c} with particle clouds sampled from the cluster density.
  std::vector<std::vector<int>> cluster_tracks(prior.clusters.size());
  const double vsig = motion.has_velocity() ? motion.params().velocity_sigma : 0.0;
  for (std::size_t c = 0; c < prior.clusters.size(); ++c) {
    const auto& cl = prior.clusters[c];
    for (int i = 1; i <= cl.max_cardinality(); ++i) {
      auto pos = sample_n(cl.spatial, static_cast<std::size_t>(fp.particles), rng);
      ParticleCloud cloud = ParticleCloud::from_positions(pos);
      if (vsig > 0.0)
        for (std::size_t p = 0; p < cloud.size(); ++p) {
          cloud.vx[p] = vsig * rng.normal();
          cloud.vy[p] = vsig * rng.normal();
        }
      cluster_tracks[c].push_back(static_cast<int>(g.tracks.size()));
      g.tracks.push_back(Track{Label::prior(static_cast<int>(c), i),
                               std::make_shared<TrackDensity>(std::move(cloud))});
    }
  }

  // Options per cluster: k with rho_c(k) > 0, sorted by weight (largest first).
  std::vector<std::vector<Option>> opts(prior.clusters.size());
  out.full_hypotheses = 1.0;
  for (std::size_t c = 0; c < prior.clusters.size(); ++c) {
    const auto& rho = prior.clusters[c].cardinality;
    for (std::size_t k = 0; k < rho.size(); ++k)
      if (rho[k] > 0.0) opts[c].push_back({static_cast<int>(k), std::log(rho[k])});
    std::stable_sort(opts[c].begin(), opts[c].end(),
                     [](const Option& a, const Option& b) { return a.log_w > b.log_w; });
    out.full_hypotheses *= static_cast<double>(opts[c].size());
  }

  // Exact k-best enumeration of the product (best-first search over index vectors; a
  // successor increments one coordinate, and only coordinates at or after the last one
  // incremented, so every combination is reached exactly once).
  std::priority_queue<std::pair<Node, std::size_t>> pq;  // node, first coordinate allowed
  auto weight_of = [&](const std::vector<int>& idx) {
    double w = 0.0;
    for (std::size_t c = 0; c < idx.size(); ++c) w += opts[c][static_cast<std::size_t>(idx[c])].log_w;
    return w;
  };
  std::vector<int> start(prior.clusters.size(), 0);
  pq.push({Node{weight_of(start), start}, 0});
  double kept = 0.0;
  while (!pq.empty() && static_cast<int>(g.hyps.size()) < fp.max_hypotheses) {
    auto [node, from] = pq.top();
    pq.pop();
    Hypothesis h;
    h.log_w = node.log_w;
    for (std::size_t c = 0; c < node.idx.size(); ++c) {
      const int k = opts[c][static_cast<std::size_t>(node.idx[c])].k;
      for (int i = 0; i < k; ++i) h.tracks.push_back(cluster_tracks[c][static_cast<std::size_t>(i)]);
    }
    std::sort(h.tracks.begin(), h.tracks.end());
    kept += std::exp(h.log_w);
    g.hyps.push_back(std::move(h));
    for (std::size_t c = from; c < node.idx.size(); ++c) {
      if (static_cast<std::size_t>(node.idx[c]) + 1 >= opts[c].size()) continue;
      Node next = node;
      ++next.idx[c];
      next.log_w = weight_of(next.idx);
      pq.push({std::move(next), c});
    }
  }
  out.dropped_mass = std::max(0.0, 1.0 - kept);
  g.normalise();
  return out;
}

}  // namespace unisat
