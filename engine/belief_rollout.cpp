#include "engine/belief_rollout.h"

#include <cmath>

#include "engine/log_math.h"

namespace unisat {

BeliefRollout::BeliefRollout(const Lmb& lmb, const std::set<Label>& estimated, const MotionModel& motion,
                             const SensorModel& sensor, double survival_gm, double survival_smc,
                             double entropy_cell_m)
    : motion_(&motion),
      sensor_(&sensor),
      survival_gm_(survival_gm),
      survival_smc_(survival_smc),
      cell_m_(entropy_cell_m) {
  comps_.reserve(lmb.components.size());
  for (const auto& c : lmb.components) {
    Component k;
    k.label = c.label;
    k.r = c.r;
    k.density = std::make_shared<const TrackDensity>(c.density);
    k.H = density_entropy(c.density, entropy_cell_m);
    k.estimated = estimated.count(c.label) > 0;
    k.mean_m = c.moments().pos_mean();
    comps_.push_back(std::move(k));
  }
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
    const auto* g = std::get_if<Gaussian>(c.density.get());
    c.r *= g ? ps_gm : ps_smc;
    if (g) {
      Gaussian p = *g;
      for (int s = 0; s < steps; ++s) p = motion_->predict(p);
      c.mean_m = p.pos_mean();
      c.H = gaussian_entropy(p.pos_cov());
      c.density = std::make_shared<const TrackDensity>(std::move(p));
    }
  }
}

double BeliefRollout::observe_ideal(const Vec2& agent) {
  const SensorModel& s = *sensor_;
  const double r_out2 = s.params().r_out * s.params().r_out;
  double reduction = 0.0;
  for (auto& c : comps_) {
    const double before = c.h();
    const double pd_mean = s.p_d(agent, c.mean_m.x(), c.mean_m.y());
    const bool detect = c.estimated && pd_mean > 0.0;
    if (const auto* g = std::get_if<Gaussian>(c.density.get())) {
      if (pd_mean <= 0.0) continue;
      if (detect) {
        Gaussian post = *g;
        const Mat2 S = g->pos_cov() + s.R();
        const Eigen::Matrix<double, 4, 2> PHt = g->cov.leftCols<2>();
        post.cov = g->cov - PHt * S.inverse() * PHt.transpose();
        post.cov = 0.5 * (post.cov + post.cov.transpose());
        c.H = gaussian_entropy(post.pos_cov());
        c.density = std::make_shared<const TrackDensity>(std::move(post));
        c.r = 1.0;
      } else {
        const double eta = 1.0 - pd_mean;
        c.r = c.r * eta / (1.0 - c.r + c.r * eta);
      }
    } else {
      const auto& cloud = std::get<ParticleCloud>(*c.density);
      // Particles under the sensor and their P_D.
      std::vector<std::pair<std::size_t, double>> in_view;
      const double ax = agent.x(), ay = agent.y();
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const double dx = cloud.px[i] - ax, dy = cloud.py[i] - ay;
        const double d2 = dx * dx + dy * dy;
        if (d2 >= r_out2) continue;
        const double pd = s.p_d_at_distance(std::sqrt(d2));
        if (pd > 0.0) in_view.emplace_back(i, pd);
      }
      if (in_view.empty()) continue;
      ParticleCloud post;
      if (detect) {
        post.resize(in_view.size());
        for (std::size_t k = 0; k < in_view.size(); ++k) {
          const auto [i, pd] = in_view[k];
          post.px[k] = cloud.px[i];
          post.py[k] = cloud.py[i];
          post.vx[k] = cloud.vx[i];
          post.vy[k] = cloud.vy[i];
          post.log_w[k] = cloud.log_w[i] + std::log(pd) +
                          s.log_likelihood(c.mean_m.x(), c.mean_m.y(), cloud.px[i], cloud.py[i]);
        }
        if (post.normalise() == kNegInf) continue;
        c.r = 1.0;
      } else {
        post = cloud;
        double detect_mass = 0.0;
        for (const auto& [i, pd] : in_view) {
          detect_mass += std::exp(cloud.log_w[i]) * pd;
          post.log_w[i] += safe_log(1.0 - pd);
        }
        if (post.normalise() == kNegInf) {
          // Every particle was certainly seen: the label cannot exist.
          c.r = 0.0;
          continue;
        }
        const double eta = std::max(0.0, 1.0 - detect_mass);
        c.r = c.r * eta / (1.0 - c.r + c.r * eta);
      }
      c.H = cloud_entropy(post, cell_m_);
      c.mean_m = post.moments().pos_mean();
      c.density = std::make_shared<const TrackDensity>(std::move(post));
    }
    reduction += before - c.h();
  }
  return reduction;
}

}  // namespace unisat
