#include "engine/planning/belief_rollout.h"

#include <cmath>
#include <numbers>

#include "engine/belief/measurement_update.h"
#include "engine/core/log_math.h"

namespace unisat {
namespace {

/// log N(z; H m, H P H' + R) of a Gaussian part.
double log_gaussian_likelihood(const Gaussian& g, const Vec2& z, const SensorModel& s) {
  const Mat2 S = g.pos_cov() + s.R();
  const Vec2 e = z - g.pos_mean();
  const Eigen::LLT<Mat2> llt(S);
  const Mat2 L = llt.matrixL();
  return -std::log(2.0 * std::numbers::pi) - (std::log(L(0, 0)) + std::log(L(1, 1))) - 0.5 * e.dot(llt.solve(e));
}

}  // namespace

BeliefRollout::BeliefRollout(const Lmb& lmb, const std::map<Label, Gaussian>& estimated, const MotionModel& motion,
                             const SensorModel& sensor, double survival_gm, double survival_smc,
                             const EntropyParams& entropy)
    : motion_(&motion),
      sensor_(&sensor),
      survival_gm_(survival_gm),
      survival_smc_(survival_smc),
      entropy_(entropy) {
  comps_.reserve(lmb.components.size());
  for (const auto& c : lmb.components) {
    Component k;
    k.label = c.label;
    k.r = c.r;
    k.smc_weight = c.smc_weight;
    if (c.smc_weight > 0.0) {
      k.cloud = std::make_shared<const ParticleCloud>(c.cloud);
      k.smc_figure = smc_part_figure(c.cloud, entropy_);
    }
    k.gm = c.gm;
    const auto it = estimated.find(c.label);
    k.estimated = it != estimated.end();
    if (k.estimated) k.est_state = it->second.mean;
    refresh_gm(k);
    refresh_h(k);
    comps_.push_back(std::move(k));
  }
}

void BeliefRollout::refresh_gm(Component& c) const {
  if (c.gm.empty()) {
    c.gm_entropy = 0.0;
    return;
  }
  if (c.gm.size() == 1) {
    c.gm_entropy = gaussian_entropy(c.gm.front().g.pos_cov());
    return;
  }
  std::vector<GaussianPart> norm = c.gm;
  double total = 0.0;
  for (const auto& p : norm) total += p.weight;
  if (total > 0.0)
    for (auto& p : norm) p.weight /= total;
  c.gm_entropy = gaussian_mixture_entropy(norm);
}

void BeliefRollout::refresh_h(Component& c) const {
  c.H = mixture_entropy(c.r, c.smc_weight, c.smc_figure, c.gm_entropy, entropy_);
}

double BeliefRollout::entropy() const {
  double h = 0.0;
  for (const auto& c : comps_) h += c.h();
  return h;
}

void BeliefRollout::predict(int steps) {
  if (steps <= 0) return;
  const double ps_gm = std::pow(survival_gm_, steps), ps_smc = std::pow(survival_smc_, steps);
  for (auto& c : comps_) {
    if (c.estimated) {
      Gaussian e;
      e.mean = c.est_state;
      for (int s = 0; s < steps; ++s) e.mean = motion_->F() * e.mean;
      c.est_state = e.mean;
    }
    if (c.gm.empty()) {
      c.r *= ps_smc;
      refresh_h(c);
      continue;
    }
    for (auto& p : c.gm)
      for (int s = 0; s < steps; ++s) p.g = motion_->predict(p.g);
    // State-dependent survival of a mixture: r' = r sum_k pi_k P_S,k, pi_k' ~ pi_k P_S,k.
    const double surv = c.smc_weight * ps_smc + (1.0 - c.smc_weight) * ps_gm;
    c.r *= surv;
    if (surv > 0.0) {
      c.smc_weight = c.smc_weight * ps_smc / surv;
      for (auto& p : c.gm) p.weight *= ps_gm / surv;
    }
    refresh_gm(c);
    refresh_h(c);
  }
}

double BeliefRollout::observe_ideal(const Vec2& agent) {
  const SensorModel& s = *sensor_;
  double reduction = 0.0;
  for (auto& c : comps_) {
    const double before = c.h();
    const Vec2 z = c.est_state.head<2>();
    const bool detect = c.estimated && s.p_d(agent, z.x(), z.y()) > 0.0;
    ParticlesInView in_view;
    if (c.cloud) in_view = particles_in_view(*c.cloud, agent, s);
    bool gm_in_view = false;
    std::vector<double> gm_pd(c.gm.size());
    for (std::size_t k = 0; k < c.gm.size(); ++k) {
      gm_pd[k] = s.p_d(agent, c.gm[k].g.mean(0), c.gm[k].g.mean(1));
      gm_in_view = gm_in_view || gm_pd[k] > 0.0;
    }
    if (in_view.empty() && !gm_in_view) continue;  // nothing under the sensor, nothing changes

    if (detect) {
      // Every part's likelihood of the ideal measurement z; the parts updated with z.
      std::shared_ptr<const ParticleCloud> post_cloud;
      double log_ls = kNegInf;
      if (c.cloud && !in_view.empty()) {
        std::vector<double> log_pd(in_view.size());
        for (std::size_t k = 0; k < in_view.size(); ++k) log_pd[k] = std::log(in_view.p_d[k]);
        ParticleCloud post = detected_particles(*c.cloud, in_view, log_pd, z, s);
        log_ls = post.normalise();  // log <P_D g(z | .), p_s>
        if (log_ls > kNegInf) post_cloud = std::make_shared<const ParticleCloud>(std::move(post));
      }
      std::vector<double> terms;
      terms.push_back(c.smc_weight > 0.0 ? std::log(c.smc_weight) + log_ls : kNegInf);
      std::vector<double> log_lk(c.gm.size(), kNegInf);
      for (std::size_t k = 0; k < c.gm.size(); ++k) {
        if (gm_pd[k] <= 0.0 || !(c.gm[k].weight > 0.0)) continue;
        log_lk[k] = std::log(gm_pd[k]) + log_gaussian_likelihood(c.gm[k].g, z, s);
        terms.push_back(std::log(c.gm[k].weight) + log_lk[k]);
      }
      const double log_l = log_sum_exp(terms);
      if (log_l == kNegInf) continue;  // no part could have produced z
      c.smc_weight = c.smc_weight > 0.0 && log_ls > kNegInf ? std::exp(std::log(c.smc_weight) + log_ls - log_l) : 0.0;
      if (c.smc_weight > 0.0) {
        c.cloud = std::move(post_cloud);
        c.smc_figure = smc_part_figure(*c.cloud, entropy_);
      } else {
        c.cloud.reset();
        c.smc_figure = 0.0;
      }
      std::vector<GaussianPart> gm;
      for (std::size_t k = 0; k < c.gm.size(); ++k) {
        if (log_lk[k] == kNegInf) continue;
        gm.push_back(GaussianPart{std::exp(std::log(c.gm[k].weight) + log_lk[k] - log_l), kalman_update(c.gm[k].g, z, s)});
      }
      c.gm = std::move(gm);
      c.r = 1.0;
    } else {
      // Negative observation of every part: eta_k = <1 - P_D, p_k>.
      double eta_s = 1.0;
      std::shared_ptr<const ParticleCloud> post_cloud = c.cloud;
      if (c.cloud && !in_view.empty()) {
        ParticleCloud post = *c.cloud;
        double detect_mass = 0.0;
        for (std::size_t k = 0; k < in_view.size(); ++k) {
          const auto i = static_cast<std::size_t>(in_view.index[k]);
          detect_mass += std::exp(c.cloud->log_w[i]) * in_view.p_d[k];
          post.log_w[i] += safe_log(1.0 - in_view.p_d[k]);
        }
        eta_s = std::max(0.0, 1.0 - detect_mass);
        if (post.normalise() == kNegInf) {
          eta_s = 0.0;  // every particle was certainly seen
          post_cloud.reset();
        } else {
          post_cloud = std::make_shared<const ParticleCloud>(std::move(post));
        }
      }
      double eta = c.smc_weight * eta_s;
      for (std::size_t k = 0; k < c.gm.size(); ++k) eta += c.gm[k].weight * (1.0 - gm_pd[k]);
      if (!(eta > 0.0)) {
        c.r = 0.0;  // the label cannot exist
        reduction += before - c.h();
        continue;
      }
      c.smc_weight = c.smc_weight * eta_s / eta;
      if (c.smc_weight > 0.0 && post_cloud) {
        if (post_cloud != c.cloud) {
          c.cloud = std::move(post_cloud);
          c.smc_figure = smc_part_figure(*c.cloud, entropy_);
        }
      } else {
        c.smc_weight = 0.0;
        c.cloud.reset();
        c.smc_figure = 0.0;
      }
      std::vector<GaussianPart> gm;
      for (std::size_t k = 0; k < c.gm.size(); ++k) {
        const double w = c.gm[k].weight * (1.0 - gm_pd[k]) / eta;
        if (w > 0.0) gm.push_back(GaussianPart{w, c.gm[k].g});
      }
      c.gm = std::move(gm);
      c.r = c.r * eta / (1.0 - c.r + c.r * eta);
    }
    refresh_gm(c);
    refresh_h(c);
    reduction += before - c.h();
  }
  return reduction;
}

}  // namespace unisat
