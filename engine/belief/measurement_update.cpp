#include "engine/belief/measurement_update.h"

#include <cmath>

namespace unisat {

ParticlesInView particles_in_view(const ParticleCloud& c, const Vec2& agent_m, const SensorModel& s) {
  ParticlesInView v;
  const double r2 = s.params().r_out * s.params().r_out;
  const double ax = agent_m.x(), ay = agent_m.y();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double dx = c.px[i] - ax, dy = c.py[i] - ay;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= r2) continue;
    const double pd = s.p_d_at_distance(std::sqrt(d2));
    if (pd <= 0.0) continue;
    v.index.push_back(static_cast<int>(i));
    v.p_d.push_back(pd);
  }
  return v;
}

ParticleCloud detected_particles(const ParticleCloud& c, const ParticlesInView& in_view,
                                 const std::vector<double>& log_pd, const Vec2& z, const SensorModel& s) {
  ParticleCloud out;
  out.resize(in_view.size());
  for (std::size_t k = 0; k < in_view.size(); ++k) {
    const auto i = static_cast<std::size_t>(in_view.index[k]);
    out.px[k] = c.px[i];
    out.py[k] = c.py[i];
    out.vx[k] = c.vx[i];
    out.vy[k] = c.vy[i];
    out.log_w[k] = c.log_w[i] + log_pd[k] + s.log_likelihood(z.x(), z.y(), c.px[i], c.py[i]);
  }
  return out;
}

Gaussian kalman_update(const Gaussian& g, const Vec2& z, const SensorModel& s) {
  const Mat2 S = g.pos_cov() + s.R();
  const Eigen::Matrix<double, 4, 2> PHt = g.cov.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> K = PHt * S.inverse();
  Gaussian out;
  out.mean = g.mean + K * (z - g.pos_mean());
  out.cov = g.cov - K * PHt.transpose();
  out.cov = 0.5 * (out.cov + out.cov.transpose());
  return out;
}

}  // namespace unisat
