#include "engine/entropy.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace unisat {

double bernoulli_entropy(double r) {
  double h = 0.0;
  if (r > 0.0) h -= r * std::log(r);
  if (r < 1.0) h -= (1.0 - r) * std::log1p(-r);
  return h;
}

double gaussian_entropy(const Mat2& cov_m2) {
  const double det = cov_m2.determinant();
  // A degenerate covariance has -inf differential entropy; keep the figure finite and
  // monotone by flooring the determinant at (1 mm^2)^2.
  const double d = std::max(det, 1e-12);
  return 0.5 * std::log(std::pow(2.0 * std::numbers::pi * std::numbers::e, 2) * d);
}

double cloud_entropy(const ParticleCloud& c, double cell_m) {
  const std::size_t n = c.size();
  if (n == 0) return 0.0;
  std::vector<std::pair<std::int64_t, double>> cells;
  cells.reserve(n);
  const double inv = 1.0 / cell_m;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = std::exp(c.log_w[i]);
    if (w <= 0.0) continue;
    const auto cx = static_cast<std::int64_t>(std::floor(c.px[i] * inv));
    const auto cy = static_cast<std::int64_t>(std::floor(c.py[i] * inv));
    cells.emplace_back((cx << 32) ^ (cy & 0xffffffffLL), w);
  }
  std::sort(cells.begin(), cells.end());
  double total = 0.0;
  for (const auto& [k, w] : cells) total += w;
  const double log_area = 2.0 * std::log(cell_m);
  double h = 0.0;
  for (std::size_t i = 0; i < cells.size();) {
    double p = 0.0;
    std::size_t j = i;
    for (; j < cells.size() && cells[j].first == cells[i].first; ++j) p += cells[j].second;
    p /= total;
    h -= p * (std::log(p) - log_area);
    i = j;
  }
  return h;
}

double density_entropy(const TrackDensity& d, double cell_m) {
  if (const auto* c = std::get_if<ParticleCloud>(&d)) return cloud_entropy(*c, cell_m);
  return gaussian_entropy(std::get<Gaussian>(d).pos_cov());
}

double lmb_entropy(const Lmb& lmb, double cell_m) {
  double h = 0.0;
  for (const auto& c : lmb.components) h += bernoulli_entropy(c.r) + c.r * density_entropy(c.density, cell_m);
  return h;
}

}  // namespace unisat
