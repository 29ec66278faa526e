// The belief a planner rolls forward along a candidate trajectory (science brief section 5):
// the LMB approximation of the GLMB, predicted to each sample point and updated with the
// predicted ideal measurement set (PIMS; Mahler 2007):
//
//   a label the estimator says exists, whose mean the sensor would see, is detected at its
//   mean with no noise, no clutter and no miss: GM tracks take the Kalman covariance update
//   (mean unchanged) and SMC clouds are reweighted by P_D(x) N(mean; x, R); r becomes 1;
//   every other label under the sensor gets a negative observation: SMC particles are
//   reweighted by 1 - P_D(x) (GM: 1 - P_D(mean)) and
//       r' = r eta / (1 - r + r eta),  eta = <1 - P_D, p>.
//
// Prediction: r' = P_S^k r with the P_S of the track's kind (as in the filter); GM:
// P' = F P F' + Q per step; SMC clouds keep their particles (a 40-step random walk of 1 m/step spreads by about 6 m, under the 10 m entropy cell; the
// planner stays deterministic). Densities are shared copy-on-write, so rolling out 13
// candidates does not copy clouds that never come under the sensor.
#pragma once

#include <memory>
#include <set>
#include <vector>

#include "engine/belief/entropy.h"
#include "engine/belief/lmb.h"
#include "engine/models/motion_model.h"
#include "engine/models/sensor_model.h"

namespace unisat {

class BeliefRollout {
 public:
  BeliefRollout(const Lmb& lmb, const std::set<Label>& estimated, const MotionModel& motion,
                const SensorModel& sensor, double survival_gm, double survival_smc, double entropy_cell_m);

  /// h(X) of the rolled-out LMB.
  double entropy() const;
  /// Prediction by `steps` time steps.
  void predict(int steps);
  /// PIMS update for an agent at `agent_m`; returns the entropy reduction h(before) - h(after).
  double observe_ideal(const Vec2& agent_m);

  struct Component {
    Label label;
    double r = 0.0;
    std::shared_ptr<const TrackDensity> density;
    double H = 0.0;  ///< H(p) of the density
    bool estimated = false;
    Vec2 mean_m = Vec2::Zero();
    double h() const { return bernoulli_entropy(r) + r * H; }
  };
  const std::vector<Component>& components() const { return comps_; }

 private:
  std::vector<Component> comps_;
  const MotionModel* motion_;
  const SensorModel* sensor_;
  double survival_gm_;
  double survival_smc_;
  double cell_m_;
};

}  // namespace unisat
