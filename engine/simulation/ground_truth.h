// Ground truth for simulation (science brief section 7): for each cluster draw
// n ~ rho_c and n positions from its spatial density, then, every step, each object lasts
// with the world's survival P_S (it dies with 1 - P_S, as the filter's model says) and the
// ones that last move by the motion model, kept inside the workspace. All draws come from the
// caller's generator.
#pragma once

#include <vector>

#include "engine/models/motion_model.h"
#include "engine/models/population_prior.h"
#include "engine/core/rng.h"
#include "engine/models/workspace.h"

namespace unisat {

struct TruthObject {
  int id = 0;        ///< stable identity over the run
  int cluster = 0;   ///< the true cluster it was drawn from
  Vec4 state = Vec4::Zero();
  Vec2 pos() const { return state.head<2>(); }
};

/// Draws a cardinality from a pmf (inversion).
int sample_cardinality(const std::vector<double>& pmf, Rng& rng);

/// Objects drawn from the true clusters, clamped to the workspace.
std::vector<TruthObject> draw_truth(const PopulationPrior& truth, const MotionModel& motion,
                                    const Workspace& ws, Rng& rng);

/// One step of survival: each object is removed with probability 1 - survival (one uniform draw
/// per object, in order); survival 1 draws nothing and removes nothing. Returns how many died.
int apply_survival(std::vector<TruthObject>& objects, double survival, Rng& rng);

/// One step of motion for every object; positions are clamped to the workspace.
void move_truth(std::vector<TruthObject>& objects, const MotionModel& motion, const Workspace& ws, Rng& rng);

std::vector<Vec2> positions(const std::vector<TruthObject>& objects);

}  // namespace unisat
