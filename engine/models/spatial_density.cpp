#include "engine/models/spatial_density.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace unisat {
namespace {

constexpr std::size_t kMaxPolygonVertices = 10000;
constexpr std::size_t kMaxGridCells = 4'000'000;
constexpr int kMaxMixtureDepth = 8;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

Validation validate_at(const SpatialDensity& d, int depth);

Validation validate_gaussian(const GaussianSpatial& g) {
  if (!is_finite(g.mean_m.x()) || !is_finite(g.mean_m.y()))
    return ParamError{"/mean", "must be two finite numbers"};
  const Mat2& c = g.cov_m2;
  for (int i = 0; i < 4; ++i)
    if (!is_finite(c.data()[i])) return ParamError{"/cov", "must hold finite numbers"};
  if (std::abs(c(0, 1) - c(1, 0)) > 1e-9 * std::max(1.0, std::abs(c(0, 1))))
    return ParamError{"/cov", "must be symmetric"};
  if (!(c(0, 0) > 0.0) || !(c.determinant() > 0.0))
    return ParamError{"/cov", "must be positive definite"};
  return std::nullopt;
}

Validation validate_polygon(const UniformPolygonSpatial& p) {
  const auto& v = p.vertices_m;
  if (auto e = validate_simple_polygon(v, kMaxPolygonVertices)) return e->prefixed("/vertices");
  return std::nullopt;
}

Validation validate_grid(const GridSpatial& g) {
  if (!is_finite(g.origin_m.x()) || !is_finite(g.origin_m.y()))
    return ParamError{"/origin", "must be two finite numbers"};
  if (!is_finite(g.cell_m) || g.cell_m <= 0.0) return ParamError{"/cell", "must be a finite number > 0"};
  if (g.weights.empty() || g.weights.front().empty())
    return ParamError{"/weights", "must be a non-empty matrix"};
  const std::size_t cols = g.weights.front().size();
  if (g.weights.size() * cols > kMaxGridCells)
    return ParamError{"/weights", "has more than " + std::to_string(kMaxGridCells) + " cells"};
  double total = 0.0;
  for (std::size_t i = 0; i < g.weights.size(); ++i) {
    if (g.weights[i].size() != cols)
      return ParamError{"/weights/" + std::to_string(i), "must have as many cells as row 0"};
    for (std::size_t j = 0; j < cols; ++j) {
      const double w = g.weights[i][j];
      if (!is_finite(w) || w < 0.0)
        return ParamError{"/weights/" + std::to_string(i) + "/" + std::to_string(j),
                          "must be a finite number >= 0"};
      total += w;
    }
  }
  if (!(total > 0.0)) return ParamError{"/weights", "must not be all zero"};
  return std::nullopt;
}

Validation validate_mixture(const MixtureSpatial& m, int depth) {
  if (depth > kMaxMixtureDepth)
    return ParamError{"", "mixtures nest deeper than " + std::to_string(kMaxMixtureDepth)};
  if (m.components.empty()) return ParamError{"/components", "must not be empty"};
  double total = 0.0;
  for (std::size_t i = 0; i < m.components.size(); ++i) {
    const auto& c = m.components[i];
    const std::string at = "/components/" + std::to_string(i);
    if (!is_finite(c.weight) || c.weight <= 0.0) return ParamError{at + "/weight", "must be > 0"};
    total += c.weight;
    if (auto e = validate_at(c.density, depth + 1)) return e->prefixed(at + "/spatial");
  }
  if (std::abs(total - 1.0) > 1e-6) return ParamError{"/components", "weights must sum to 1 within 1e-6"};
  return std::nullopt;
}

Validation validate_at(const SpatialDensity& d, int depth) {
  return std::visit(
      [depth](const auto& x) -> Validation {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, GaussianSpatial>) return validate_gaussian(x);
        if constexpr (std::is_same_v<T, UniformPolygonSpatial>) return validate_polygon(x);
        if constexpr (std::is_same_v<T, GridSpatial>) return validate_grid(x);
        if constexpr (std::is_same_v<T, std::shared_ptr<MixtureSpatial>>) {
          if (!x) return ParamError{"", "mixture is missing"};
          return validate_mixture(*x, depth);
        }
      },
      d);
}

struct Bounds {
  Vec2 lo, hi;
};

Bounds polygon_bounds(const std::vector<Vec2>& v) {
  Bounds b{v.front(), v.front()};
  for (const auto& p : v) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  return b;
}

double grid_total(const GridSpatial& g) {
  double t = 0.0;
  for (const auto& row : g.weights)
    for (double w : row) t += w;
  return t;
}

}  // namespace

Validation validate(const SpatialDensity& d) { return validate_at(d, 0); }

Vec2 sample(const SpatialDensity& d, Rng& rng) {
  return std::visit(
      [&rng](const auto& x) -> Vec2 {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, GaussianSpatial>) {
          const Mat2 L = x.cov_m2.llt().matrixL();
          const double a = rng.normal(), b = rng.normal();
          return x.mean_m + L * Vec2(a, b);
        }
        if constexpr (std::is_same_v<T, UniformPolygonSpatial>) {
          // Rejection from the bounding box: exact, and the expected number of tries is
          // bbox area / polygon area.
          const Bounds b = polygon_bounds(x.vertices_m);
          for (;;) {
            const Vec2 p(rng.uniform(b.lo.x(), b.hi.x()), rng.uniform(b.lo.y(), b.hi.y()));
            if (polygon_contains(x.vertices_m, p)) return p;
          }
        }
        if constexpr (std::is_same_v<T, GridSpatial>) {
          return sample_n(SpatialDensity(x), 1, rng).front();
        }
        if constexpr (std::is_same_v<T, std::shared_ptr<MixtureSpatial>>) {
          double u = rng.uniform();
          const auto& comps = x->components;
          for (std::size_t i = 0; i + 1 < comps.size(); ++i) {
            if (u < comps[i].weight) return sample(comps[i].density, rng);
            u -= comps[i].weight;
          }
          return sample(comps.back().density, rng);
        }
      },
      d);
}

std::vector<Vec2> sample_n(const SpatialDensity& d, std::size_t n, Rng& rng) {
  std::vector<Vec2> out;
  out.reserve(n);
  if (const auto* g = std::get_if<GridSpatial>(&d)) {
    const std::size_t cols = g->weights.front().size();
    std::vector<double> cum;
    cum.reserve(g->weights.size() * cols);
    double t = 0.0;
    for (const auto& row : g->weights)
      for (double w : row) cum.push_back(t += w);
    for (std::size_t k = 0; k < n; ++k) {
      const double u = rng.uniform() * t;
      auto it = std::upper_bound(cum.begin(), cum.end(), u);
      if (it == cum.end()) --it;
      // Skip zero-weight cells that share the cumulative value of their predecessor.
      const auto idx = static_cast<std::size_t>(it - cum.begin());
      const std::size_t i = idx / cols, j = idx % cols;
      out.push_back(g->origin_m + g->cell_m * Vec2(static_cast<double>(j) + rng.uniform(),
                                                   static_cast<double>(i) + rng.uniform()));
    }
    return out;
  }
  if (const auto* m = std::get_if<std::shared_ptr<MixtureSpatial>>(&d)) {
    // Draw each point's component first, then sample each component in one batch.
    const auto& comps = (*m)->components;
    std::vector<std::size_t> count(comps.size(), 0);
    for (std::size_t k = 0; k < n; ++k) {
      double u = rng.uniform();
      std::size_t c = 0;
      while (c + 1 < comps.size() && u >= comps[c].weight) u -= comps[c++].weight;
      ++count[c];
    }
    for (std::size_t c = 0; c < comps.size(); ++c) {
      auto part = sample_n(comps[c].density, count[c], rng);
      out.insert(out.end(), part.begin(), part.end());
    }
    return out;
  }
  for (std::size_t k = 0; k < n; ++k) out.push_back(sample(d, rng));
  return out;
}

double pdf(const SpatialDensity& d, const Vec2& p) {
  return std::visit(
      [&p](const auto& x) -> double {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, GaussianSpatial>) {
          const Vec2 e = p - x.mean_m;
          const double q = e.dot(x.cov_m2.ldlt().solve(e));
          return std::exp(-0.5 * q) / (2.0 * std::numbers::pi * std::sqrt(x.cov_m2.determinant()));
        }
        if constexpr (std::is_same_v<T, UniformPolygonSpatial>) {
          return polygon_contains(x.vertices_m, p) ? 1.0 / std::abs(polygon_signed_area(x.vertices_m))
                                                   : 0.0;
        }
        if constexpr (std::is_same_v<T, GridSpatial>) {
          const Vec2 q = (p - x.origin_m) / x.cell_m;
          if (q.x() < 0.0 || q.y() < 0.0) return 0.0;
          const auto j = static_cast<std::size_t>(q.x());
          const auto i = static_cast<std::size_t>(q.y());
          if (i >= x.weights.size() || j >= x.weights.front().size()) return 0.0;
          return x.weights[i][j] / (grid_total(x) * x.cell_m * x.cell_m);
        }
        if constexpr (std::is_same_v<T, std::shared_ptr<MixtureSpatial>>) {
          double s = 0.0;
          for (const auto& c : x->components) s += c.weight * pdf(c.density, p);
          return s;
        }
      },
      d);
}

Vec2 mean(const SpatialDensity& d) {
  return std::visit(
      [](const auto& x) -> Vec2 {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, GaussianSpatial>) return x.mean_m;
        if constexpr (std::is_same_v<T, UniformPolygonSpatial>) {
          // Centroid of a simple polygon.
          const auto& v = x.vertices_m;
          Vec2 c = Vec2::Zero();
          for (std::size_t i = 0, n = v.size(); i < n; ++i) {
            const Vec2 &a = v[i], &b = v[(i + 1) % n];
            c += (a + b) * cross(a, b);
          }
          return c / (6.0 * polygon_signed_area(v));
        }
        if constexpr (std::is_same_v<T, GridSpatial>) {
          Vec2 c = Vec2::Zero();
          for (std::size_t i = 0; i < x.weights.size(); ++i)
            for (std::size_t j = 0; j < x.weights[i].size(); ++j)
              c += x.weights[i][j] *
                   (x.origin_m + x.cell_m * Vec2(static_cast<double>(j) + 0.5, static_cast<double>(i) + 0.5));
          return c / grid_total(x);
        }
        if constexpr (std::is_same_v<T, std::shared_ptr<MixtureSpatial>>) {
          Vec2 c = Vec2::Zero();
          for (const auto& comp : x->components) c += comp.weight * mean(comp.density);
          return c;
        }
      },
      d);
}

}  // namespace unisat
