// The search map of the multi-objective baseline (Nguyen et al. 2023): a grid over the
// workspace holding, per cell, the probability that an undiscovered object is there.
// Initialised, as the paper's baseline is, without knowing where the prior puts the objects:
// the prior's expected number of objects spread uniformly over the search area (o = 1 -
// exp(-lambda), lambda = E[N] a / A for a cell of area a inside the area A, 0 outside). The
// `informed` variant (planner "multiobjective-informed") starts from the prior's intensity
// instead (lambda the expected number of objects in the cell), the same spatial knowledge
// UniSaT gets. Every scan applies the negative observation
//   o' = o (1 - P_D) / (1 - o P_D)
// to the cells under the sensor.
#pragma once

#include <vector>

#include "engine/models/population_prior.h"
#include "engine/models/sensor_model.h"
#include "engine/models/workspace.h"

namespace unisat {

class OccupancyGrid {
 public:
  enum class Start { Uniform, Informed };
  OccupancyGrid(const Workspace& ws, const PopulationPrior& prior, double cell_m, Start start = Start::Uniform);

  /// Negative observation of every cell under the sensor.
  void observe(const Vec2& agent_m, const SensorModel& sensor);
  /// Probability of discovering an object from agent_m: sum_cells o P_D.
  double discovery(const Vec2& agent_m, const SensorModel& sensor) const;
  double total() const;

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  double cell_m() const { return cell_m_; }
  const std::vector<double>& occupancy() const { return occ_; }

 private:
  template <typename F>
  void for_cells_in_view(const Vec2& agent_m, const SensorModel& sensor, F&& f) const;

  int cols_, rows_;
  double cell_m_;
  std::vector<double> occ_;  ///< row-major, row = y index
};

}  // namespace unisat
