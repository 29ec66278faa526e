#include "engine/belief/entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>
#include <vector>

#include "engine/core/log_math.h"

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

namespace {

/// The histogram entropy over cells given in the order of their keys, each cell's weights
/// ascending: the order a sort of (key, weight) pairs gives, so that every sum below runs in
/// the same order whichever way the cells were grouped (bit-identical results).
template <class ForEachCell>
double entropy_of_cells(ForEachCell&& for_each_cell, double cell_m) {
  double total = 0.0;
  for_each_cell([&](const double* w, std::size_t k) {
    for (std::size_t i = 0; i < k; ++i) total += w[i];
  });
  const double log_area = 2.0 * std::log(cell_m);
  double h = 0.0;
  for_each_cell([&](const double* w, std::size_t k) {
    double p = 0.0;
    for (std::size_t i = 0; i < k; ++i) p += w[i];
    p /= total;
    h -= p * (std::log(p) - log_area);
  });
  return h;
}

}  // namespace

double cloud_entropy(const ParticleCloud& c, double cell_m) { return cloud_entropy(c.px, c.py, c.log_w, cell_m); }

double cloud_entropy(std::span<const double> px, std::span<const double> py, std::span<const double> log_w,
                     double cell_m) {
  struct View {
    std::span<const double> px, py, log_w;
    std::size_t size() const { return px.size(); }
  } c{px, py, log_w};
  const std::size_t n = c.size();
  if (n == 0) return 0.0;
  const double inv = 1.0 / cell_m;
  std::vector<std::int64_t> cx, cy;
  std::vector<double> w;
  cx.reserve(n);
  cy.reserve(n);
  w.reserve(n);
  std::int64_t x0 = 0, x1 = -1, y0 = 0, y1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = std::exp(c.log_w[i]);
    if (wi <= 0.0) continue;
    const auto x = static_cast<std::int64_t>(std::floor(c.px[i] * inv));
    const auto y = static_cast<std::int64_t>(std::floor(c.py[i] * inv));
    if (w.empty()) {
      x0 = x1 = x;
      y0 = y1 = y;
    }
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    cx.push_back(x);
    cy.push_back(y);
    w.push_back(wi);
  }
  const std::size_t m = w.size();
  // Cells over a box not much larger than the cloud: bucketed by a counting sort in key order
  // ((x, y) for y >= 0), the cost linear in the particles. The profile of the planning step
  // had the general sort below as its largest cost (21%).
  const std::int64_t nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  const bool dense = m > 0 && y0 >= 0 && y1 < (std::int64_t{1} << 31) && x0 > -(std::int64_t{1} << 31) &&
                     x1 < (std::int64_t{1} << 31) && nx <= static_cast<std::int64_t>(8 * m + 1024) &&
                     ny <= static_cast<std::int64_t>(8 * m + 1024) &&
                     nx * ny <= static_cast<std::int64_t>(8 * m + 1024);
  if (dense) {
    const auto cells = static_cast<std::size_t>(nx * ny);
    std::vector<std::uint32_t> start(cells + 1, 0);
    std::vector<std::size_t> idx(m);
    for (std::size_t i = 0; i < m; ++i) {
      idx[i] = static_cast<std::size_t>((cx[i] - x0) * ny + (cy[i] - y0));
      ++start[idx[i] + 1];
    }
    for (std::size_t k = 0; k < cells; ++k) start[k + 1] += start[k];
    std::vector<double> sorted(m);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < m; ++i) sorted[fill[idx[i]]++] = w[i];
    for (std::size_t k = 0; k < cells; ++k)
      if (start[k + 1] - start[k] > 1) std::sort(sorted.begin() + start[k], sorted.begin() + start[k + 1]);
    return entropy_of_cells(
        [&](auto&& f) {
          for (std::size_t k = 0; k < cells; ++k)
            if (start[k + 1] > start[k]) f(sorted.data() + start[k], start[k + 1] - start[k]);
        },
        cell_m);
  }
  std::vector<std::pair<std::int64_t, double>> keyed(m);
  for (std::size_t i = 0; i < m; ++i) keyed[i] = {(cx[i] << 32) ^ (cy[i] & 0xffffffffLL), w[i]};
  std::sort(keyed.begin(), keyed.end());
  std::vector<double> sorted(m);
  for (std::size_t i = 0; i < m; ++i) sorted[i] = keyed[i].second;
  return entropy_of_cells(
      [&](auto&& f) {
        for (std::size_t i = 0; i < m;) {
          std::size_t j = i;
          while (j < m && keyed[j].first == keyed[i].first) ++j;
          f(sorted.data() + i, j - i);
          i = j;
        }
      },
      cell_m);
}

double weights_entropy(const ParticleCloud& c) { return weights_entropy(c.log_w); }

double weights_entropy(std::span<const double> log_w) {
  // Equal weights (a cloud drawn or resampled, and not reweighted since): ln N, no exp.
  if (!log_w.empty() && std::all_of(log_w.begin(), log_w.end(), [&](double x) { return x == log_w[0]; }))
    return std::log(static_cast<double>(log_w.size()));
  double h = 0.0;
  for (double lw : log_w)
    if (lw > kNegInf) h -= std::exp(lw) * lw;
  return h;
}

double smc_part_figure(const ParticleCloud& c, const EntropyParams& p) {
  return p.smc == SmcEntropy::Weights ? weights_entropy(c) : cloud_entropy(c, p.cell_m);
}

double smc_part_entropy(double figure, double r, const EntropyParams& p) {
  if (p.smc == SmcEntropy::Histogram) return figure;
  return r > 0.0 ? figure - std::log(r) : figure;
}

double gaussian_mixture_entropy(const std::vector<GaussianPart>& parts) {
  if (parts.empty()) return 0.0;
  if (parts.size() == 1) return gaussian_entropy(parts.front().g.pos_cov());
  // Per component: the position covariance (floored like gaussian_entropy's determinant),
  // its Cholesky factor, inverse and log normaliser.
  struct Comp {
    double log_w;
    Vec2 m;
    Mat2 L, inv;
    double log_norm;  // -ln(2 pi) - 0.5 ln det
  };
  std::vector<Comp> comps;
  double total = 0.0;
  for (const auto& p : parts) total += p.weight;
  for (const auto& p : parts) {
    if (!(p.weight > 0.0)) continue;
    Mat2 S = p.g.pos_cov();
    if (S.determinant() < 1e-12) S += Mat2::Identity() * 1e-6;
    const Eigen::LLT<Mat2> llt(S);
    Comp c;
    c.log_w = std::log(p.weight / total);
    c.m = p.g.pos_mean();
    c.L = llt.matrixL();
    c.inv = S.inverse();
    c.log_norm = -std::log(2.0 * std::numbers::pi) - (std::log(c.L(0, 0)) + std::log(c.L(1, 1)));
    comps.push_back(c);
  }
  if (comps.size() == 1) {
    for (const auto& p : parts)
      if (p.weight > 0.0) return gaussian_entropy(p.g.pos_cov());
  }
  const double s2 = std::sqrt(2.0);
  double h = 0.0;
  std::vector<double> terms(comps.size());
  for (const auto& k : comps) {
    double e = 0.0;  // (1/4) sum over the sigma points of ln p(x)
    for (int i = 0; i < 2; ++i)
      for (double sign : {1.0, -1.0}) {
        const Vec2 x = k.m + sign * s2 * k.L.col(i);
        for (std::size_t j = 0; j < comps.size(); ++j) {
          const Vec2 d = x - comps[j].m;
          terms[j] = comps[j].log_w + comps[j].log_norm - 0.5 * d.dot(comps[j].inv * d);
        }
        e += 0.25 * log_sum_exp(terms);
      }
    h -= std::exp(k.log_w) * e;
  }
  return h;
}

double mixture_entropy(double r, double smc_weight, double smc_figure, double gm_entropy, const EntropyParams& p) {
  if (smc_weight >= 1.0) return smc_part_entropy(smc_figure, r, p);
  if (smc_weight <= 0.0) return gm_entropy;
  return bernoulli_entropy(smc_weight) + smc_weight * smc_part_entropy(smc_figure, r, p) +
         (1.0 - smc_weight) * gm_entropy;
}

double label_entropy(double r, double H) { return r > 0.0 ? bernoulli_entropy(r) + r * H : 0.0; }

double component_entropy(const LmbComponent& c, const EntropyParams& p) {
  const double fig = c.smc_weight > 0.0 && c.cloud ? smc_part_figure(*c.cloud, p) : 0.0;
  const double hg = c.gm.empty() ? 0.0 : gaussian_mixture_entropy(c.gm);
  return mixture_entropy(c.r, c.smc_weight, fig, hg, p);
}

double lmb_entropy(const Lmb& lmb, const EntropyParams& p) {
  double h = 0.0;
  for (const auto& c : lmb.components) h += label_entropy(c.r, component_entropy(c, p));
  return h;
}

}  // namespace unisat
