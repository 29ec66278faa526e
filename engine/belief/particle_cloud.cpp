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
  // One pass for the weights and the mean, one for the ten distinct second moments.
  Gaussian g;
  g.mean.setZero();
  g.cov.setZero();
  const std::size_t n = size();
  if (n == 0) return g;
  std::vector<double> w(n);
  double wsum = 0.0, m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = w[i] = std::exp(log_w[i]);
    wsum += wi;
    m0 += wi * px[i];
    m1 += wi * py[i];
    m2 += wi * vx[i];
    m3 += wi * vy[i];
  }
  if (!(wsum > 0.0)) return g;
  m0 /= wsum;
  m1 /= wsum;
  m2 /= wsum;
  m3 /= wsum;
  double c00 = 0, c01 = 0, c02 = 0, c03 = 0, c11 = 0, c12 = 0, c13 = 0, c22 = 0, c23 = 0, c33 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = w[i];
    const double e0 = px[i] - m0, e1 = py[i] - m1, e2 = vx[i] - m2, e3 = vy[i] - m3;
    c00 += wi * e0 * e0;
    c01 += wi * e0 * e1;
    c02 += wi * e0 * e2;
    c03 += wi * e0 * e3;
    c11 += wi * e1 * e1;
    c12 += wi * e1 * e2;
    c13 += wi * e1 * e3;
    c22 += wi * e2 * e2;
    c23 += wi * e2 * e3;
    c33 += wi * e3 * e3;
  }
  g.mean << m0, m1, m2, m3;
  g.cov << c00, c01, c02, c03, c01, c11, c12, c13, c02, c12, c22, c23, c03, c13, c23, c33;
  g.cov /= wsum;
  return g;
}

double ParticleCloud::position_spread2() const {
  const std::size_t n = size();
  double wsum = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = std::exp(log_w[i]);
    wsum += wi;
    sx += wi * px[i];
    sy += wi * py[i];
  }
  if (!(wsum > 0.0)) return 0.0;
  sx /= wsum;
  sy /= wsum;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = std::exp(log_w[i]);
    sxx += wi * (px[i] - sx) * (px[i] - sx);
    syy += wi * (py[i] - sy) * (py[i] - sy);
  }
  return (sxx + syy) / wsum;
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
