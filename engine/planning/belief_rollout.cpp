#include "engine/planning/belief_rollout.h"

#include <cmath>
#include <numbers>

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
    if (c.smc_weight > 0.0 && c.cloud) set_cloud(k, c.cloud);
    k.gm = c.gm;
    const auto it = estimated.find(c.label);
    k.estimated = it != estimated.end();
    if (k.estimated) k.est_state = it->second.mean;
    refresh_gm(k);
    refresh_h(k);
    comps_.push_back(std::move(k));
  }
}

void BeliefRollout::set_cloud(Component& c, std::shared_ptr<const ParticleCloud> cloud) const {
  c.cloud = std::move(cloud);
  c.log_w.reset();
  c.smc_figure = smc_part_figure(*c.cloud, entropy_);
  // The bounding box, so that a sensor disc that misses it costs nothing more.
  const ParticleCloud& p = *c.cloud;
  if (p.size() == 0) return;
  c.box[0] = c.box[1] = p.px[0];
  c.box[2] = c.box[3] = p.py[0];
  for (std::size_t i = 1; i < p.size(); ++i) {
    c.box[0] = std::min(c.box[0], p.px[i]);
    c.box[1] = std::max(c.box[1], p.px[i]);
    c.box[2] = std::min(c.box[2], p.py[i]);
    c.box[3] = std::max(c.box[3], p.py[i]);
  }
}

const BeliefRollout::Component::View& BeliefRollout::in_view(Component& c, const Vec2& agent,
                                                               const SensorModel& sensor) const {
  static const Component::View none{nullptr, nullptr, Vec2::Zero(), std::make_shared<const ParticlesInView>(),
                                    std::make_shared<const std::vector<double>>()};
  const double R = sensor.params().r_out;
  if (!c.cloud || agent.x() + R < c.box[0] || agent.x() - R > c.box[1] || agent.y() + R < c.box[2] ||
      agent.y() - R > c.box[3])
    return none;
  Component::View& v = c.view;
  if (v.seen && v.cloud == c.cloud && v.sensor == &sensor && v.at_m == agent) return v;
  auto seen = std::make_shared<ParticlesInView>(particles_in_view(*c.cloud, agent, sensor));
  auto log_miss = std::make_shared<std::vector<double>>(seen->size());
  for (std::size_t k = 0; k < seen->size(); ++k) (*log_miss)[k] = safe_log(1.0 - seen->p_d[k]);
  v = Component::View{c.cloud, &sensor, agent, std::move(seen), std::move(log_miss)};
  return v;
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

void BeliefRollout::fresh(Component& c) const {
  if (!c.stale) return;
  refresh_gm(c);
  refresh_h(c);
  c.stale = false;
}

double BeliefRollout::entropy() {
  double h = 0.0;
  for (auto& c : comps_) {
    fresh(c);
    h += c.h();
  }
  return h;
}

std::vector<double> BeliefRollout::entropies() {
  std::vector<double> out;
  out.reserve(comps_.size());
  for (auto& c : comps_) {
    fresh(c);
    out.push_back(c.h());
  }
  return out;
}

double BeliefRollout::reduction_from(const std::vector<double>& h_seen) {
  double d = 0.0;
  for (std::size_t k = 0; k < comps_.size(); ++k) {
    Component& c = comps_[k];
    if (!c.observed) continue;
    fresh(c);
    d += h_seen[k] - c.h();
  }
  return d;
}

const std::vector<BeliefRollout::Component>& BeliefRollout::components() {
  for (auto& c : comps_) fresh(c);
  return comps_;
}

void BeliefRollout::predict(int steps) {
  if (steps <= 0) return;
  const double ps_gm = std::pow(survival_gm_, steps), ps_smc = std::pow(survival_smc_, steps);
  const MotionModel::Transition tr = motion_->transition(steps);
  for (auto& c : comps_) {
    if (c.estimated) c.est_state = tr.F * c.est_state;
    if (c.gm.empty()) {
      if (ps_smc != 1.0) {
        c.r *= ps_smc;
        c.stale = true;
      }
      continue;
    }
    for (auto& p : c.gm) p.g = MotionModel::predict(p.g, tr);
    // State-dependent survival of a mixture: r' = r sum_k pi_k P_S,k, pi_k' ~ pi_k P_S,k.
    const double surv = c.smc_weight * ps_smc + (1.0 - c.smc_weight) * ps_gm;
    c.r *= surv;
    if (surv > 0.0) {
      c.smc_weight = c.smc_weight * ps_smc / surv;
      for (auto& p : c.gm) p.weight *= ps_gm / surv;
    }
    // The entropies wait until a point observes this label (most are out of view) or the
    // entropy is asked for.
    c.stale = true;
  }
}

double BeliefRollout::observe_ideal(const Vec2& agent) { return observe_ideal(agent, *sensor_); }

double BeliefRollout::observe_ideal(const Vec2& agent, const SensorModel& s) {
  double reduction = 0.0;
  for (auto& c : comps_) {
    const Vec2 z = c.est_state.head<2>();
    const bool detect = c.estimated && s.p_d(agent, z.x(), z.y()) > 0.0;
    // A copy of the view's pointers: the update below may replace the cloud (and so the view).
    const Component::View view = in_view(c, agent, s);
    const ParticlesInView& seen = *view.seen;
    const std::vector<double>& log_miss = *view.log_miss;
    bool gm_in_view = false;
    std::vector<double> gm_pd(c.gm.size());
    for (std::size_t k = 0; k < c.gm.size(); ++k) {
      gm_pd[k] = s.p_d(agent, c.gm[k].g.mean(0), c.gm[k].g.mean(1));
      gm_in_view = gm_in_view || gm_pd[k] > 0.0;
    }
    if (seen.empty() && !gm_in_view) continue;  // nothing under the sensor, nothing changes
    fresh(c);
    c.observed = true;
    const double before = c.h();

    if (detect) {
      // Every part's likelihood of the ideal measurement z; the parts updated with z.
      std::shared_ptr<const ParticleCloud> post_cloud;
      double log_ls = kNegInf;
      if (c.cloud && !seen.empty()) {
        // The particles under the sensor reweighted by P_D(x) N(z; x, R), with the current weights.
        const std::vector<double>& lw = c.weights();
        ParticleCloud post;
        post.resize(seen.size());
        for (std::size_t k = 0; k < seen.size(); ++k) {
          const auto i = static_cast<std::size_t>(seen.index[k]);
          post.px[k] = c.cloud->px[i];
          post.py[k] = c.cloud->py[i];
          post.vx[k] = c.cloud->vx[i];
          post.vy[k] = c.cloud->vy[i];
          post.log_w[k] = lw[i] + std::log(seen.p_d[k]) + s.log_likelihood(z.x(), z.y(), post.px[k], post.py[k]);
        }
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
        set_cloud(c, std::move(post_cloud));
      } else {
        c.cloud.reset();
        c.log_w.reset();
        c.smc_figure = 0.0;
      }
      std::vector<GaussianPart> gm;
      for (std::size_t k = 0; k < c.gm.size(); ++k) {
        if (log_lk[k] == kNegInf) continue;
        gm.push_back(GaussianPart{std::exp(std::log(c.gm[k].weight) + log_lk[k] - log_l), kalman_update(c.gm[k].g, z, s)});
      }
      c.gm = std::move(gm);
      c.r = 1.0;
      c.detected = true;
    } else {
      // Negative observation of every part: eta_k = <1 - P_D, p_k>.
      double eta_s = 1.0;
      std::shared_ptr<const std::vector<double>> post_w;
      double post_fig = c.smc_figure;
      if (c.cloud && !seen.empty()) {
        // w_i' = w_i (1 - P_D(x_i)) / eta_s: the weights change only under the sensor, and the
        // paper's figure -w' ln w follows from theirs alone:
        //   H' = (H + sum_in w P_D ln w - sum_in w f ln f) / eta_s + ln eta_s,  f = 1 - P_D.
        const std::vector<double>& lw = c.weights();
        double detect_mass = 0.0, in_terms = 0.0;
        auto nw = std::make_shared<std::vector<double>>(lw);
        for (std::size_t k = 0; k < seen.size(); ++k) {
          const auto i = static_cast<std::size_t>(seen.index[k]);
          const double w = std::exp(lw[i]), pd = seen.p_d[k], f = 1.0 - pd;
          detect_mass += w * pd;
          in_terms += w * pd * lw[i] - (f > 0.0 ? w * f * log_miss[k] : 0.0);
          (*nw)[i] += log_miss[k];
        }
        eta_s = std::max(0.0, 1.0 - detect_mass);
        if (eta_s > 0.0) {
          const double l_eta = std::log(eta_s);
          for (double& x : *nw) x -= l_eta;
          post_w = std::move(nw);
          post_fig = entropy_.smc == SmcEntropy::Weights
                         ? (c.smc_figure + in_terms) / eta_s + l_eta
                         : cloud_entropy(c.cloud->px, c.cloud->py, *post_w, entropy_.cell_m);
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
      if (c.smc_weight > 0.0) {
        if (post_w) {
          c.log_w = std::move(post_w);
          c.smc_figure = post_fig;
        }
      } else {
        c.smc_weight = 0.0;
        c.cloud.reset();
        c.log_w.reset();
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
