#include "engine/planning/belief_rollout.h"

#include <cmath>

#include "engine/core/log_math.h"
#include "engine/belief/measurement_update.h"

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
  double reduction = 0.0;
  for (auto& c : comps_) {
    const double before = c.h();
    const double pd_mean = s.p_d(agent, c.mean_m.x(), c.mean_m.y());
    const bool detect = c.estimated && pd_mean > 0.0;
    if (const auto* g = std::get_if<Gaussian>(c.density.get())) {
      if (pd_mean <= 0.0) continue;
      if (detect) {
        Gaussian post = kalman_update(*g, g->pos_mean(), s);  // ideal: z at the mean
        c.H = gaussian_entropy(post.pos_cov());
        c.density = std::make_shared<const TrackDensity>(std::move(post));
        c.r = 1.0;
      } else {
        const double eta = 1.0 - pd_mean;
        c.r = c.r * eta / (1.0 - c.r + c.r * eta);
      }
    } else {
      const auto& cloud = std::get<ParticleCloud>(*c.density);
      const ParticlesInView in_view = particles_in_view(cloud, agent, s);
      if (in_view.empty()) continue;
      ParticleCloud post;
      if (detect) {
        std::vector<double> log_pd(in_view.size());
        for (std::size_t k = 0; k < in_view.size(); ++k) log_pd[k] = std::log(in_view.p_d[k]);
        post = detected_particles(cloud, in_view, log_pd, c.mean_m, s);  // ideal: z at the mean
        if (post.normalise() == kNegInf) continue;
        c.r = 1.0;
      } else {
        post = cloud;
        double detect_mass = 0.0;
        for (std::size_t k = 0; k < in_view.size(); ++k) {
          const auto i = static_cast<std::size_t>(in_view.index[k]);
          detect_mass += std::exp(cloud.log_w[i]) * in_view.p_d[k];
          post.log_w[i] += safe_log(1.0 - in_view.p_d[k]);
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
