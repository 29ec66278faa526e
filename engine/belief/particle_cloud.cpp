#include "engine/belief/particle_cloud.h"

#include <cmath>

#include "engine/core/log_math.h"

namespace unisat {

void ParticleCloud::resize(std::size_t n) {
  px.resize(n);
  py.resize(n);
  vx.resize(n);
  vy.resize(n);
  log_w.resize(n);
}

ParticleCloud ParticleCloud::from_positions(const std::vector<Vec2>& pos) {
  ParticleCloud c;
  c.resize(pos.size());
  const double lw = pos.empty() ? 0.0 : -std::log(static_cast<double>(pos.size()));
  for (std::size_t i = 0; i < pos.size(); ++i) {
    c.px[i] = pos[i].x();
    c.py[i] = pos[i].y();
    c.vx[i] = c.vy[i] = 0.0;
    c.log_w[i] = lw;
  }
  return c;
}

double ParticleCloud::normalise() {
  const double total = log_sum_exp(log_w);
  if (total == kNegInf) return total;
  for (double& w : log_w) w -= total;
  return total;
}

double ParticleCloud::ess() const {
  double s = 0.0;
  for (double lw : log_w) s += std::exp(2.0 * lw);
  return s > 0.0 ? 1.0 / s : 0.0;
}

Gaussian ParticleCloud::moments() const {
  Gaussian g;
  g.mean.setZero();
  const std::size_t n = size();
  double wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = std::exp(log_w[i]);
    wsum += w;
    g.mean += w * Vec4(px[i], py[i], vx[i], vy[i]);
  }
  if (wsum > 0.0) g.mean /= wsum;
  g.cov.setZero();
  for (std::size_t i = 0; i < n; ++i) {
    const double w = std::exp(log_w[i]);
    if (w == 0.0) continue;
    const Vec4 e = Vec4(px[i], py[i], vx[i], vy[i]) - g.mean;
    g.cov.noalias() += w * e * e.transpose();
  }
  if (wsum > 0.0) g.cov /= wsum;
  return g;
}

void ParticleCloud::resample(std::size_t n, Rng& rng) {
  const std::size_t m = size();
  ParticleCloud out;
  out.resize(n);
  const double step = 1.0 / static_cast<double>(n);
  double u = rng.uniform() * step;
  double cum = m > 0 ? std::exp(log_w[0]) : 0.0;
  std::size_t j = 0;
  const double lw = -std::log(static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    while (u > cum && j + 1 < m) cum += std::exp(log_w[++j]);
    out.px[i] = px[j];
    out.py[i] = py[j];
    out.vx[i] = vx[j];
    out.vy[i] = vy[j];
    out.log_w[i] = lw;
    u += step;
  }
  *this = std::move(out);
}

}  // namespace unisat
