// Spatial prior densities over the workspace (science brief section 1): a Gaussian, a
// uniform density over a simple polygon, a weighted grid (raster), or a mixture of these.
// Each can be validated, sampled with a seeded generator, and evaluated.
#pragma once

#include <memory>
#include <variant>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/models/polygon.h"
#include "engine/core/rng.h"
#include "engine/core/state.h"

namespace unisat {

struct GaussianSpatial {
  Vec2 mean_m = Vec2::Zero();
  Mat2 cov_m2 = Mat2::Identity();
};

struct UniformPolygonSpatial {
  std::vector<Vec2> vertices_m;  ///< a simple polygon, either orientation
};

/// Cell (i, j) covers x in [origin.x + j*cell, origin.x + (j+1)*cell) and
/// y in [origin.y + i*cell, origin.y + (i+1)*cell): row i runs along x, rows go north.
struct GridSpatial {
  Vec2 origin_m = Vec2::Zero();
  double cell_m = 10.0;
  std::vector<std::vector<double>> weights;  ///< non-negative, not all zero, rectangular
};

struct MixtureSpatial;

using SpatialDensity =
    std::variant<GaussianSpatial, UniformPolygonSpatial, GridSpatial, std::shared_ptr<MixtureSpatial>>;

struct MixtureComponent {
  double weight = 1.0;
  SpatialDensity density;
};

struct MixtureSpatial {
  std::vector<MixtureComponent> components;  ///< weights > 0 summing to 1
};

Validation validate(const SpatialDensity& d);
/// One position drawn from the density.
Vec2 sample(const SpatialDensity& d, Rng& rng);
/// n positions drawn from the density; grids build their cumulative table once, so this is
/// the call to use for particle clouds.
std::vector<Vec2> sample_n(const SpatialDensity& d, std::size_t n, Rng& rng);
/// Density value at p (1/m^2).
double pdf(const SpatialDensity& d, const Vec2& p);
/// Mean position of the density.
Vec2 mean(const SpatialDensity& d);

}  // namespace unisat
