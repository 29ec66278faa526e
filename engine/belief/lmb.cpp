#include "engine/belief/lmb.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/log_math.h"

namespace unisat {

LmbComponent LmbComponent::of(const Label& label, double r, const TrackDensity& d) {
  return of(label, r, std::make_shared<const TrackDensity>(d));
}

LmbComponent LmbComponent::of(const Label& label, double r, const std::shared_ptr<const TrackDensity>& d) {
  LmbComponent c;
  c.label = label;
  c.r = r;
  if (const auto* cl = std::get_if<ParticleCloud>(d.get())) {
    c.smc_weight = 1.0;
    c.cloud = std::shared_ptr<const ParticleCloud>(d, cl);  // aliasing: shares the track's density
  } else {
    c.gm.push_back(GaussianPart{1.0, std::get<Gaussian>(*d)});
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
  if (gm.empty()) return cloud ? cloud->moments() : Gaussian{};
  if (smc_weight <= 0.0) return gm.size() == 1 ? gm.front().g : moment_match(gm);
  std::vector<GaussianPart> parts = gm;
  parts.push_back(GaussianPart{smc_weight, cloud->moments()});
  return moment_match(parts);
}

namespace {

/// Moment-matches `b` into `a`.
void merge_into(GaussianPart& a, const GaussianPart& b) {
  const double w = a.weight + b.weight;
  a.g = moment_match({a, b});
  a.weight = w;
}

/// Parts sorted heaviest first. A part whose mean lies within 0.1 standard deviation of a
/// heavier kept part (Mahalanobis distance^2 < 0.01 in the kept part's position covariance) and
/// whose covariance differs from it by less than 10% is merged into it: the histories of a
/// found object that differ by one missed or one old measurement (their entropies agree to
/// far better than the estimator's own error). Then the kMaxGaussianParts heaviest are kept
/// and each lighter one is merged into the kept part nearest to it.
void cap_parts(std::vector<GaussianPart>& parts) {
  auto heavier = [](const GaussianPart& a, const GaussianPart& b) { return a.weight > b.weight; };
  std::stable_sort(parts.begin(), parts.end(), heavier);
  std::vector<GaussianPart> kept;
  std::vector<Mat2> inv;
  for (const auto& p : parts) {
    bool merged = false;
    for (std::size_t k = 0; k < kept.size() && !merged; ++k) {
      const Vec2 e = p.g.pos_mean() - kept[k].g.pos_mean();
      if (e.dot(inv[k] * e) >= 0.01) continue;
      if ((p.g.cov - kept[k].g.cov).norm() >= 0.1 * kept[k].g.cov.norm()) continue;
      merge_into(kept[k], p);
      merged = true;
    }
    if (!merged) {
      kept.push_back(p);
      inv.push_back(p.g.pos_cov().inverse());
    }
  }
  std::stable_sort(kept.begin(), kept.end(), heavier);
  if (kept.size() > kMaxGaussianParts) {
    std::vector<GaussianPart> top(kept.begin(), kept.begin() + kMaxGaussianParts);
    inv.clear();
    for (const auto& k : top) inv.push_back(k.g.pos_cov().inverse());
    for (std::size_t i = kMaxGaussianParts; i < kept.size(); ++i) {
      std::size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < top.size(); ++k) {
        const Vec2 e = kept[i].g.pos_mean() - top[k].g.pos_mean();
        const double d = e.dot(inv[k] * e);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      merge_into(top[best], kept[i]);
    }
    kept = std::move(top);
    std::stable_sort(kept.begin(), kept.end(), heavier);
  }
  parts = std::move(kept);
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
      c = LmbComponent::of(label, c.r, g.tracks[static_cast<std::size_t>(ts.front())].density);
    } else {
      ParticleCloud pooled;
      // The SMC histories pooled into one cloud (weights pi_h w_i within the SMC part), the
      // GM histories as components.
      for (int t : ts) {
        const Track& tr = g.tracks[static_cast<std::size_t>(t)];
        const double w = track_w[static_cast<std::size_t>(t)];
        if (const auto* cl = tr.cloud()) {
          const double lpi = std::log(w / smc_w);
          pooled.px.insert(pooled.px.end(), cl->px.begin(), cl->px.end());
          pooled.py.insert(pooled.py.end(), cl->py.begin(), cl->py.end());
          pooled.vx.insert(pooled.vx.end(), cl->vx.begin(), cl->vx.end());
          pooled.vy.insert(pooled.vy.end(), cl->vy.begin(), cl->vy.end());
          for (double lw : cl->log_w) pooled.log_w.push_back(lw + lpi);
        } else {
          c.gm.push_back(GaussianPart{w / c.r, *tr.gaussian()});
        }
      }
      if (smc_w > 0.0) {
        pooled.normalise();
        c.cloud = std::make_shared<const ParticleCloud>(std::move(pooled));
      }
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
