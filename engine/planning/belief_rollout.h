// The belief a planner rolls forward along a candidate trajectory (science brief section 5):
// the LMB approximation of the GLMB, predicted to each sample point and updated with the
// predicted ideal measurement set (PIMS; Mahler 2007). Each label keeps its mixture
// (lmb.h): an SMC part (a particle cloud, P_D per particle) and GM parts (Gaussians, P_D at
// each part's mean), each with the survival of its kind.
//
//   A label the estimator says exists, whose estimated position z the sensor would see, is
//   detected at z with no noise, no clutter and no miss: every part is updated with z and
//   reweighted by its likelihood of it, pi_k' ~ pi_k <P_D g(z | .), p_k> (GM parts: the
//   Kalman update; the SMC part: its particles under the sensor reweighted by
//   P_D(x) N(z; x, R)); r becomes 1.
//   Every other label with mass under the sensor gets a negative observation: each part is
//   reweighted by eta_k = <1 - P_D, p_k> (the SMC particles by 1 - P_D(x)), pi_k' ~ pi_k eta_k,
//   and  r' = r eta / (1 - r + r eta),  eta = sum_k pi_k eta_k.
//
// Prediction: every part by its kind, r' = r sum_k pi_k P_S,k^n and pi_k' ~ pi_k P_S,k^n (the
// P_S of the part's kind, as in the filter); GM parts P' = F P F' + Q per step, the estimated
// position by F; SMC clouds keep their particles (a 40-step random walk of 1 m/step spreads by
// about 6 m; the planner stays deterministic). Clouds are shared copy-on-write, so rolling out
// 13 candidates does not copy clouds that never come under the sensor.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "engine/belief/entropy.h"
#include "engine/belief/lmb.h"
#include "engine/belief/measurement_update.h"
#include "engine/models/motion_model.h"
#include "engine/models/sensor_model.h"

namespace unisat {

class BeliefRollout {
 public:
  /// `estimated`: the labels of the estimate with their estimated state (the PIMS detects
  /// them there).
  BeliefRollout(const Lmb& lmb, const std::map<Label, Gaussian>& estimated, const MotionModel& motion,
                const SensorModel& sensor, double survival_gm, double survival_smc, const EntropyParams& entropy);

  /// h(X) of the rolled-out LMB.
  double entropy();
  /// The entropy of every component, in component order (refreshed).
  std::vector<double> entropies();
  /// sum over the components an observation has changed in this rollout of h_seen(k) - h(k):
  /// with `h_seen` the entropies of the same rollout predicted the same way and never observed
  /// (entropies() of it), h(X) = sum_k h_seen(k) - this, exactly in exact arithmetic, at the
  /// cost of the observed components only (every other one is its prediction, h = h_seen).
  double reduction_from(const std::vector<double>& h_seen);
  /// Prediction by `steps` time steps.
  void predict(int steps);
  /// PIMS update for an agent at `agent_m`; returns the entropy reduction h(before) - h(after).
  double observe_ideal(const Vec2& agent_m);
  /// The same with another sensor (a team member's own).
  double observe_ideal(const Vec2& agent_m, const SensorModel& sensor);

  struct Component {
    Label label;
    double r = 0.0;
    double smc_weight = 0.0;
    /// The SMC part: positions shared by every candidate's rollout (and with the filter's LMB);
    /// null when smc_weight = 0. Its current weights are `log_w` once a negative observation
    /// changed them (they are the cloud's own while null).
    std::shared_ptr<const ParticleCloud> cloud;
    std::shared_ptr<const std::vector<double>> log_w;
    double box[4] = {0, 0, 0, 0};                ///< the cloud's x0, x1, y0, y1 (metres)
    double smc_figure = 0.0;                     ///< smc_part_figure of the SMC part
    std::vector<GaussianPart> gm;                ///< the GM parts (weights sum to 1 - smc_weight)
    double gm_entropy = 0.0;                     ///< entropy of the GM part (renormalised)
    double H = 0.0;                              ///< H(p) of the label's density (valid unless stale)
    bool stale = false;                          ///< gm_entropy and H wait for a prediction's refresh
    bool estimated = false;
    /// A PIMS detection updated it in this rollout: the filter would hold it as a found
    /// object (its cloud concentrated about the detection, converted to a GM track).
    bool detected = false;
    /// An observation (a detection or a negative one) changed it in this rollout: else it is
    /// its prediction alone.
    bool observed = false;
    Vec4 est_state = Vec4::Zero();               ///< the estimated state (PIMS detection at its position)
    /// The particles of `cloud` a sensor saw from where it last looked, with log(1 - P_D) of
    /// each: the clouds do not move in a rollout, so a path that hovers (or holds its end
    /// point) looks at the same particles again and reuses them.
    struct View {
      std::shared_ptr<const ParticleCloud> cloud;  ///< held, so that its address is not reused
      const SensorModel* sensor = nullptr;
      Vec2 at_m = Vec2::Zero();
      std::shared_ptr<const ParticlesInView> seen;
      std::shared_ptr<const std::vector<double>> log_miss;
    };
    View view;
    double h() const { return label_entropy(r, H); }  ///< requires !stale
    const std::vector<double>& weights() const { return log_w ? *log_w : cloud->log_w; }
  };
  /// The components, each refreshed (entropies up to date).
  const std::vector<Component>& components();

 private:
  void set_cloud(Component& c, std::shared_ptr<const ParticleCloud> cloud) const;
  /// The particles of c's cloud under `sensor` at agent_m (none without a cloud or when the
  /// disc misses its box), cached in c.view.
  const Component::View& in_view(Component& c, const Vec2& agent_m, const SensorModel& sensor) const;
  void refresh_gm(Component& c) const;
  void refresh_h(Component& c) const;
  void fresh(Component& c) const;  ///< recomputes a stale component's entropies

  std::vector<Component> comps_;
  const MotionModel* motion_;
  const SensorModel* sensor_;
  double survival_gm_;
  double survival_smc_;
  EntropyParams entropy_;
};

}  // namespace unisat
