// A simulated mission (science brief section 7): ground truth drawn from the scenario's
// true clusters, moving and dying as the scenario's world says (its motion and survival, the
// filter's own unless the scenario states a mismatch), the agent flying the planner's actions,
// the simulated sensor, the belief filter, and OSPA(2) between the true tracks that exist and
// the estimates, step by step.
//
// Every random stream is derived from the one seed and kept apart, so that the same seed
// gives the same world (truth, agent start, random clusters) whichever planner flies it:
// streams 0 truth, 1 sensor, 2 filter, 3 planner, 4 agent start, 5 random clusters. A team's
// agent i > 0 draws its sensor from stream 1's split(i) and its random start from stream 4's
// split(i), so agent 0 flies the same world with the same draws whatever the team's size.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "engine/belief/entropy.h"
#include "engine/belief/glmb_filter.h"
#include "engine/loop/mission_engine.h"
#include "engine/simulation/ground_truth.h"
#include "engine/simulation/ospa2.h"
#include "engine/planning/planner.h"
#include "engine/simulation/scenario.h"
#include "engine/simulation/sensor_simulator.h"

namespace unisat {

/// Which estimates OSPA(2) compares with the truth: every track of the estimate (the
/// default, as the science brief defines the estimate), SMC tracks of objects still
/// expected (placed at their cloud's mean) included, or only the found objects (GM tracks,
/// the track list an operator sees).
enum class OspaTracks { Found, All };

struct SimulationSetup {
  Scenario scenario;
  std::string planner = "unisat";
  PlannerParams planner_params;
  Ospa2Params ospa;
  OspaTracks ospa_tracks = OspaTracks::All;
  std::uint64_t seed = 1;

  Validation validate() const;
};

/// What one step did.
struct StepRecord {
  int t = 0;
  /// The team, by agent index: position, the action flown from this step to the next, the
  /// plan in force (fresh when replanned).
  std::vector<AgentStep> agents;
  bool replanned = false;
  TeamScan scans;                 ///< every agent's scan
  std::vector<Estimate> estimates;
  std::vector<TruthObject> truth;
  std::vector<double> cardinality;
  double entropy = 0.0;
  double ospa2 = 0.0;
  int hypotheses = 0;
  SearchStatus search;
};

struct SimulationSummary {
  double ospa2_final = 0.0;  ///< of the setup's OspaTracks
  double ospa2_mean = 0.0;
  double ospa2_all_final = 0.0;    ///< final OSPA(2) on every estimated track
  double ospa2_found_final = 0.0;  ///< final OSPA(2) on the found (GM) tracks only
  int plans = 0;                   ///< planning steps
  /// Share of the agents' plans that hover where the agent is: "stay", or a path that keeps it
  /// within a step's flight of where it planned over the replanning interval.
  double stay_fraction = 0.0;
  /// First time step at which P(all found) (the search readout) reached 0.9 and 0.95; -1
  /// when it never did.
  int t_all_found_90 = -1, t_all_found_95 = -1;
  /// P(all found) after the last step (0 before the first): where the search got to, also
  /// when it never reached a bound.
  double p_all_found_final = 0.0;
  std::string stop;  ///< the stop rule's reason when it ended the run before T
  int found = 0;   ///< GM estimates at the end
  int truth = 0;   ///< true objects at the end (what OSPA(2) scores then)
  int truth_died = 0;  ///< true objects that died during the run (world survival < 1)
  int steps = 0;
  std::vector<double> ospa2_curve;
};

/// The mission a setup flies and its true clusters, drawn from the seed's streams: random
/// clusters (stream 5) become both the prior and the truth, a random start (stream 4, split(i)
/// for agent i > 0) each agent's start.
Mission resolve_mission(const SimulationSetup& s, PopulationPrior& truth);

class Simulation {
 public:
  /// The setup must be valid (validate() returns nothing).
  explicit Simulation(const SimulationSetup& setup);

  /// At T, or when the mission's stop rule fired on the last step.
  bool done() const { return t_ >= duration_ || !stop_.empty(); }
  int t() const { return t_; }
  /// Why the stop rule ended the run ("" when it has not).
  const std::string& stop_reason() const { return stop_; }
  /// Runs time step t() and returns what happened. `cancel` set from another thread makes it
  /// throw Cancelled (engine/core/cancel.h); the simulation must then be discarded.
  const StepRecord& step(const std::atomic<bool>* cancel = nullptr);
  SimulationSummary summary() const;

  const Mission& mission() const { return mission_; }
  /// The team's models, by agent index.
  const std::vector<AgentModel>& agent_models() const { return agents_; }
  const GlmbFilter& filter() const { return engine_->filter(); }
  /// The last step's LMB and the rest of what the engine computed for it.
  const EngineStep& engine_step() const { return engine_step_; }
  const PopulationPrior& truth_prior() const { return truth_prior_; }
  /// The world's motion and survival (what the truth does; Scenario::world_motion/survival).
  const MotionModel& world_motion() const { return motion_; }
  double world_survival() const { return world_survival_; }

 private:
  SimulationSetup setup_;
  PopulationPrior truth_prior_;  // before mission_: the constructor fills both together
  Mission mission_;
  MotionModel motion_;       // the world's: how the truth moves (Scenario::world_motion)
  double world_survival_;    // the world's P_S per step (Scenario::world_survival)
  int deaths_ = 0;
  std::vector<SensorModel> sensors_;
  std::vector<AgentModel> agents_;
  Rng truth_rng_;
  std::vector<Rng> sensor_rngs_;
  std::unique_ptr<MissionEngine> engine_;
  EngineStep engine_step_;
  std::vector<TruthObject> objects_;
  std::vector<Vec2> positions_;
  int t_ = 0;
  int duration_ = 0;
  Ospa2Accumulator ospa_;
  Ospa2Accumulator ospa_other_;  // the other OspaTracks, for the summary
  int plans_ = 0, stays_ = 0;
  int t90_ = -1, t95_ = -1;
  std::string stop_;
  StepRecord last_;
  std::vector<double> curve_;
};

}  // namespace unisat
