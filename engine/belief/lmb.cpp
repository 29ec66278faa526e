#include "engine/belief/lmb.h"

#include <cmath>
#include <map>

#include "engine/core/log_math.h"

namespace unisat {

Lmb to_lmb(const Glmb& g) {
  // Weight of every track (label, history) summed over the hypotheses that hold it.
  std::vector<double> track_w(g.tracks.size(), 0.0);
  for (const auto& h : g.hyps)
    for (int t : h.tracks) track_w[static_cast<std::size_t>(t)] += std::exp(h.log_w);

  std::map<Label, std::vector<int>> by_label;
  for (std::size_t t = 0; t < g.tracks.size(); ++t)
    if (track_w[t] > 0.0) by_label[g.tracks[t].label].push_back(static_cast<int>(t));

  Lmb out;
  for (const auto& [label, ts] : by_label) {
    LmbComponent c;
    c.label = label;
    bool all_smc = true;
    for (int t : ts) {
      c.r += track_w[static_cast<std::size_t>(t)];
      all_smc = all_smc && g.tracks[static_cast<std::size_t>(t)].kind() == TrackKind::Smc;
    }
    if (ts.size() == 1) {
      c.density = *g.tracks[static_cast<std::size_t>(ts.front())].density;
    } else if (all_smc) {
      ParticleCloud pooled;
      for (int t : ts) {
        const auto& cl = *g.tracks[static_cast<std::size_t>(t)].cloud();
        const double lpi = std::log(track_w[static_cast<std::size_t>(t)] / c.r);
        pooled.px.insert(pooled.px.end(), cl.px.begin(), cl.px.end());
        pooled.py.insert(pooled.py.end(), cl.py.begin(), cl.py.end());
        pooled.vx.insert(pooled.vx.end(), cl.vx.begin(), cl.vx.end());
        pooled.vy.insert(pooled.vy.end(), cl.vy.begin(), cl.vy.end());
        for (double lw : cl.log_w) pooled.log_w.push_back(lw + lpi);
      }
      pooled.normalise();
      c.density = std::move(pooled);
    } else {
      // Moment matching of the mixture: mean = sum pi m, cov = sum pi (P + (m - mean)(m - mean)').
      Gaussian mm;
      mm.mean.setZero();
      std::vector<Gaussian> parts;
      for (int t : ts) parts.push_back(g.tracks[static_cast<std::size_t>(t)].moments());
      for (std::size_t k = 0; k < ts.size(); ++k)
        mm.mean += (track_w[static_cast<std::size_t>(ts[k])] / c.r) * parts[k].mean;
      mm.cov.setZero();
      for (std::size_t k = 0; k < ts.size(); ++k) {
        const Vec4 e = parts[k].mean - mm.mean;
        mm.cov += (track_w[static_cast<std::size_t>(ts[k])] / c.r) * (parts[k].cov + e * e.transpose());
      }
      c.density = mm;
    }
    c.r = std::min(c.r, 1.0);
    out.components.push_back(std::move(c));
  }
  return out;
}

}  // namespace unisat
