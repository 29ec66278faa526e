#include "engine/belief/lmb.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/log_math.h"

namespace unisat {

LmbComponent LmbComponent::of(const Label& label, double r, const TrackDensity& d) {
  LmbComponent c;
  c.label = label;
  c.r = r;
  if (const auto* cl = std::get_if<ParticleCloud>(&d)) {
    c.smc_weight = 1.0;
    c.cloud = *cl;
  } else {
    c.gm.push_back(GaussianPart{1.0, std::get<Gaussian>(d)});
  }
  return c;
}

Gaussian moment_match(const std::vector<GaussianPart>& parts) {
  // mean = sum pi m / sum pi, cov = sum pi (P + (m - mean)(m - mean)') / sum pi.
  Gaussian mm;
  mm.mean.setZero();
  mm.cov.setZero();
  double total = 0.0;
  for (const auto& p : parts) {
    total += p.weight;
    mm.mean += p.weight * p.g.mean;
  }
  if (!(total > 0.0)) return parts.empty() ? mm : parts.front().g;
  mm.mean /= total;
  for (const auto& p : parts) {
    const Vec4 e = p.g.mean - mm.mean;
    mm.cov += p.weight * (p.g.cov + e * e.transpose());
  }
  mm.cov /= total;
  return mm;
}

Gaussian LmbComponent::gm_moments() const { return moment_match(gm); }

Gaussian LmbComponent::moments() const {
  if (gm.empty()) return cloud.moments();
  if (smc_weight <= 0.0) return gm.size() == 1 ? gm.front().g : moment_match(gm);
  std::vector<GaussianPart> parts = gm;
  parts.push_back(GaussianPart{smc_weight, cloud.moments()});
  return moment_match(parts);
}

namespace {

/// Keeps the kMaxGaussianParts heaviest parts (sorted, heaviest first); each lighter one is
/// merged into the kept part nearest to it (Mahalanobis distance of the position).
void cap_parts(std::vector<GaussianPart>& parts) {
  std::stable_sort(parts.begin(), parts.end(),
                   [](const GaussianPart& a, const GaussianPart& b) { return a.weight > b.weight; });
  if (parts.size() <= kMaxGaussianParts) return;
  std::vector<GaussianPart> kept(parts.begin(), parts.begin() + kMaxGaussianParts);
  std::vector<Mat2> inv;
  for (const auto& k : kept) inv.push_back(k.g.pos_cov().inverse());
  for (std::size_t i = kMaxGaussianParts; i < parts.size(); ++i) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const Vec2 e = parts[i].g.pos_mean() - kept[k].g.pos_mean();
      const double d = e.dot(inv[k] * e);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    const double w = kept[best].weight + parts[i].weight;
    kept[best].g = moment_match({kept[best], parts[i]});
    kept[best].weight = w;
  }
  parts = std::move(kept);
  std::stable_sort(parts.begin(), parts.end(),
                   [](const GaussianPart& a, const GaussianPart& b) { return a.weight > b.weight; });
}

}  // namespace

Lmb to_lmb(const Glmb& g) {
  // Weight of every track (label, history) summed over the hypotheses that hold it.
  std::vector<double> track_w(g.tracks.size(), 0.0);
  for (const auto& h : g.hyps)
    for (int t : h.tracks) track_w[static_cast<std::size_t>(t)] += std::exp(h.log_w);

  // The tracks each label holds, labels in order (a sort of the track indices, stable: a
  // label's tracks keep their table order).
  std::vector<int> order;
  for (std::size_t t = 0; t < g.tracks.size(); ++t)
    if (track_w[t] > 0.0) order.push_back(static_cast<int>(t));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return g.tracks[static_cast<std::size_t>(a)].label < g.tracks[static_cast<std::size_t>(b)].label;
  });

  Lmb out;
  std::vector<int> ts;
  for (std::size_t i = 0; i < order.size();) {
    const Label label = g.tracks[static_cast<std::size_t>(order[i])].label;
    ts.clear();
    for (; i < order.size() && g.tracks[static_cast<std::size_t>(order[i])].label == label; ++i) ts.push_back(order[i]);
    LmbComponent c;
    c.label = label;
    double smc_w = 0.0;
    for (int t : ts) {
      const double w = track_w[static_cast<std::size_t>(t)];
      c.r += w;
      if (g.tracks[static_cast<std::size_t>(t)].kind() == TrackKind::Smc) smc_w += w;
    }
    if (ts.size() == 1) {
      c = LmbComponent::of(label, c.r, *g.tracks[static_cast<std::size_t>(ts.front())].density);
    } else {
      // The SMC histories pooled into one cloud (weights pi_h w_i within the SMC part), the
      // GM histories as components.
      for (int t : ts) {
        const Track& tr = g.tracks[static_cast<std::size_t>(t)];
        const double w = track_w[static_cast<std::size_t>(t)];
        if (const auto* cl = tr.cloud()) {
          const double lpi = std::log(w / smc_w);
          c.cloud.px.insert(c.cloud.px.end(), cl->px.begin(), cl->px.end());
          c.cloud.py.insert(c.cloud.py.end(), cl->py.begin(), cl->py.end());
          c.cloud.vx.insert(c.cloud.vx.end(), cl->vx.begin(), cl->vx.end());
          c.cloud.vy.insert(c.cloud.vy.end(), cl->vy.begin(), cl->vy.end());
          for (double lw : cl->log_w) c.cloud.log_w.push_back(lw + lpi);
        } else {
          c.gm.push_back(GaussianPart{w / c.r, *tr.gaussian()});
        }
      }
      if (smc_w > 0.0) c.cloud.normalise();
      c.smc_weight = smc_w / c.r;
      cap_parts(c.gm);
    }
    c.r = std::min(c.r, 1.0);
    out.components.push_back(std::move(c));
  }
  return out;
}

Lmb to_lmb(const FactoredGlmb& g) {
  Lmb out;
  for (const auto& f : g.factors) {
    Lmb part = to_lmb(f);
    for (auto& c : part.components) out.components.push_back(std::move(c));
  }
  std::stable_sort(out.components.begin(), out.components.end(),
                   [](const LmbComponent& a, const LmbComponent& b) { return a.label < b.label; });
  return out;
}

}  // namespace unisat
