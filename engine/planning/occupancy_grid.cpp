#include "engine/planning/occupancy_grid.h"

#include <algorithm>
#include <cmath>

namespace unisat {

OccupancyGrid::OccupancyGrid(const Workspace& ws, const PopulationPrior& prior, double cell_m, Start start)
    : cols_(std::max(1, static_cast<int>(std::ceil(ws.width_m / cell_m)))),
      rows_(std::max(1, static_cast<int>(std::ceil(ws.height_m / cell_m)))),
      cell_m_(cell_m),
      occ_(static_cast<std::size_t>(cols_ * rows_), 0.0) {
  const double area = cell_m * cell_m;
  double expected = 0.0;
  for (const auto& c : prior.clusters) expected += c.expected_cardinality();
  // Uniform start: the cells whose centre is in the search area share E[N] equally.
  int inside = 0;
  if (start == Start::Uniform)
    for (int i = 0; i < rows_; ++i)
      for (int j = 0; j < cols_; ++j) inside += ws.contains(Vec2((j + 0.5) * cell_m, (i + 0.5) * cell_m)) ? 1 : 0;
  for (int i = 0; i < rows_; ++i)
    for (int j = 0; j < cols_; ++j) {
      const Vec2 centre((j + 0.5) * cell_m, (i + 0.5) * cell_m);
      double lambda = 0.0;
      if (start == Start::Informed) {
        for (const auto& c : prior.clusters) lambda += c.expected_cardinality() * pdf(c.spatial, centre) * area;
      } else if (inside > 0 && ws.contains(centre)) {
        lambda = expected / inside;
      }
      occ_[static_cast<std::size_t>(i * cols_ + j)] = std::min(1.0 - 1e-9, -std::expm1(-lambda));
    }
}

template <typename F>
void OccupancyGrid::for_cells_in_view(const Vec2& a, const SensorModel& sensor, F&& f) const {
  const double R = sensor.params().r_out;
  const int j0 = std::max(0, static_cast<int>(std::floor((a.x() - R) / cell_m_)));
  const int j1 = std::min(cols_ - 1, static_cast<int>(std::floor((a.x() + R) / cell_m_)));
  const int i0 = std::max(0, static_cast<int>(std::floor((a.y() - R) / cell_m_)));
  const int i1 = std::min(rows_ - 1, static_cast<int>(std::floor((a.y() + R) / cell_m_)));
  for (int i = i0; i <= i1; ++i)
    for (int j = j0; j <= j1; ++j) {
      const double pd = sensor.p_d(a, (j + 0.5) * cell_m_, (i + 0.5) * cell_m_);
      if (pd > 0.0) f(static_cast<std::size_t>(i * cols_ + j), pd);
    }
}

void OccupancyGrid::observe(const Vec2& agent_m, const SensorModel& sensor) {
  for_cells_in_view(agent_m, sensor, [&](std::size_t k, double pd) {
    const double o = occ_[k];
    occ_[k] = o * (1.0 - pd) / (1.0 - o * pd);
  });
}

double OccupancyGrid::discovery(const Vec2& agent_m, const SensorModel& sensor) const {
  double s = 0.0;
  for_cells_in_view(agent_m, sensor, [&](std::size_t k, double pd) { s += occ_[k] * pd; });
  return s;
}

double OccupancyGrid::total() const {
  double s = 0.0;
  for (double o : occ_) s += o;
  return s;
}

}  // namespace unisat
