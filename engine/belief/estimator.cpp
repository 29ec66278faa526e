#include "engine/belief/estimator.h"

#include <algorithm>

namespace unisat {

int map_cardinality(const std::vector<double>& pmf) {
  int best = 0;
  for (std::size_t n = 1; n < pmf.size(); ++n)
    if (pmf[n] > pmf[static_cast<std::size_t>(best)]) best = static_cast<int>(n);
  return best;
}

std::vector<Estimate> estimate(const Glmb& g, const Lmb& lmb) {
  std::vector<Estimate> out;
  if (g.hyps.empty()) return out;
  const int n_star = map_cardinality(g.cardinality());
  const Hypothesis* best = nullptr;
  for (const auto& h : g.hyps)
    if (static_cast<int>(h.tracks.size()) == n_star && (!best || h.log_w > best->log_w)) best = &h;
  if (!best) return out;
  for (int t : best->tracks) {
    const Track& tr = g.tracks[static_cast<std::size_t>(t)];
    Estimate e;
    e.label = tr.label;
    e.kind = tr.kind();
    e.moments = tr.moments();
    auto it = std::lower_bound(lmb.components.begin(), lmb.components.end(), tr.label,
                               [](const LmbComponent& c, const Label& l) { return c.label < l; });
    if (it != lmb.components.end() && it->label == tr.label) e.r = it->r;
    out.push_back(e);
  }
  return out;
}

}  // namespace unisat
