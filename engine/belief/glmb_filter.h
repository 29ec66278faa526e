// The UniSaT belief filter: one GLMB over SMC tracks (objects expected, not yet found) and
// GM tracks (objects found), updated by the joint GLMB prediction-update of Vo, Vo and
// Hoang (2017) with negative observations (science brief section 3).
//
// For a parent hypothesis I with weight w and a map gamma over I and the birth candidates
// B, the child weight is (eq. 4-6, with the death option of the joint filter)
//
//   w' = w prod_{l in I u B} eta_l(gamma(l)),
//   eta_l(-1) = 1 - P_S            (or 1 - r_B for a birth)
//   eta_l(0)  = P_S <1 - P_D, p_l>                        negative observation
//   eta_l(j)  = P_S <P_D g(z_j | .), p_l> / kappa(z_j)     detection
//
// and a missed SMC track's particles are reweighted by 1 - P_D(x): where the sensor looked
// and saw nothing, the cloud loses mass. Densities live in a track table keyed by
// (label, association history); an update does the particle work once per distinct
// (track, gamma) pair that a surviving hypothesis uses.
//
// The belief is a product of independent factors (factored_glmb.h). A detection z_j couples
// the rows whose gate holds it: a GM row when its Mahalanobis distance e' S^-1 e to z_j is
// within the chi-square bound of FilterParams::gate (2 degrees of freedom), an SMC row when
// one of its particles under the sensor is (e' R^-1 e, the particle's own measurement
// density), a birth like a GM row; outside the gate a row's eta_l(j) is 0. Each step, the
// factors and birth candidates that one detection couples are merged (the product of their
// hypotheses, the heaviest H_max kept) and updated as one GLMB; a factor none of whose rows
// the sensor can see and none of whose rows can die keeps its weights exactly (its densities
// are predicted); the others are updated alone. With no truncation the result equals the
// joint GLMB update of the product (tests/engine/belief/test_glmb_filter.cpp checks it against a brute
// force enumeration).
//
// References: Vo and Vo (2013) "Labeled random finite sets and multi-object conjugate
// priors"; Vo, Vo and Hoang (2017) "An efficient implementation of the generalized
// labeled multi-Bernoulli filter"; Reuter et al. (2014) "The labeled multi-Bernoulli filter".
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <vector>

#include "engine/belief/belief_init.h"
#include "engine/belief/birth_places.h"
#include "engine/belief/factored_glmb.h"
#include "engine/belief/glmb.h"
#include "engine/models/mission.h"
#include "engine/models/motion_model.h"
#include "engine/core/rng.h"
#include "engine/models/sensor_model.h"

namespace unisat {

/// A birth candidate for the next step, made from a measurement no track explained well.
struct BirthCandidate {
  Label label;
  Gaussian density;
  double log_r = 0.0;
};

/// What one step did (for logs, the CLI and benchmarks).
struct StepSummary {
  int t = 0;
  int children = 0;           ///< distinct child hypotheses before pruning (all groups)
  int hypotheses = 0;         ///< after pruning and capping (sum over factors)
  /// Probability mass removed by merging, pruning and capping: 1 - prod_g (1 - removed_g)
  /// over the groups updated this step.
  double pruned_mass = 0.0;
  int factors = 0;            ///< factors of the belief after the step
  int groups = 0;             ///< groups updated jointly this step (the rest kept their weights)
  int births_used = 0;        ///< birth candidates of this step kept in some hypothesis
  int births_next = 0;        ///< birth candidates created for the next step
  int tracks = 0;             ///< distinct tracks in the table
};

class GlmbFilter {
 public:
  /// Initialises the belief from the mission's population prior. The mission must be valid.
  GlmbFilter(const Mission& mission, std::uint64_t seed);
  /// Starts from a given belief instead of the prior (tests, restored missions). Its
  /// weights must be normalised and its hypotheses must index its track table. A GLMB is
  /// taken as one factor.
  GlmbFilter(const Mission& mission, FactoredGlmb belief, std::uint64_t seed);
  GlmbFilter(const Mission& mission, Glmb belief, std::uint64_t seed);

  /// The scans of a team (TeamScan): one prediction from belief().t to scans.t, then the
  /// update with each agent's scan in turn, each with that agent's sensor (the iterated
  /// corrector: the first update is the joint prediction-update with the births of the last
  /// step, the later ones update only, with no time passing, so nothing dies and nothing is
  /// born in them). It approximates the multi-sensor GLMB update by doing the sensors'
  /// updates one after the other, each truncated on its own (hypotheses pruned and capped after
  /// every sensor, SMC clouds resampled after it) rather than the joint association of all
  /// sensors' detections at once; without truncation or resampling it is that update exactly,
  /// and the order of the sensors does not matter. Births for the next step come from every
  /// sensor's unexplained detections: label b<t>:<j> numbers the detections of the tick across
  /// the scans in order; the births at the places the tick's first sensor sees (birth_places.h)
  /// join this tick's prediction as b<t>:<n + i>, n the tick's detections. Scans of one agent with no other give exactly step(scan).
  /// An invalid team scan, or one that fails part-way, leaves the filter as it was (belief,
  /// births, random stream); pointers are into {"t", "scans": [...]}.
  Validation step(const TeamScan& scans, StepSummary* summary = nullptr, const std::atomic<bool>* cancel = nullptr);
  /// Joint prediction (from belief().t to scan.t) and update with the scan. The scan time
  /// must be >= the belief time, and strictly greater after the first update; otherwise
  /// nothing changes and the error says why. `cancel`, when set from another thread during
  /// the step, makes it throw Cancelled (engine/core/cancel.h) at its next check (per track
  /// predicted, per parent hypothesis, per track materialised); the filter is then exactly as
  /// before the step (belief, births and random stream), so it can be stepped again.
  Validation step(const Scan& scan, StepSummary* summary = nullptr, const std::atomic<bool>* cancel = nullptr);

  const FactoredGlmb& belief() const { return glmb_; }
  const BeliefInit& init_info() const { return init_; }
  const std::vector<BirthCandidate>& pending_births() const { return births_; }
  /// The birth places learnt so far (BirthPlaceMode::Learned; empty otherwise).
  const std::vector<BirthPlace>& birth_places() const { return places_; }
  const Mission& mission() const { return mission_; }
  /// The sensor of agent 0 (the mission's when it has none of its own), and of agent i.
  const SensorModel& sensor() const { return sensors_.front(); }
  const SensorModel& sensor(int agent) const { return sensors_[static_cast<std::size_t>(agent)]; }
  const MotionModel& motion() const { return motion_; }
  /// Number of updates done so far.
  int updates() const { return updates_; }

 private:
  Mission mission_;
  MotionModel motion_;
  std::vector<SensorModel> sensors_;  ///< per agent
  Rng rng_;
  BeliefInit init_;
  FactoredGlmb glmb_;
  std::vector<BirthCandidate> births_;
  int updates_ = 0;
  /// Birth places: the places, and where each birth-labelled track of the belief began (and
  /// whether its start is learnt).
  struct BirthOrigin {
    Vec2 at_m;
    bool learnt = false;
  };
  std::vector<BirthPlace> places_;
  std::map<Label, BirthOrigin> origins_;
  std::vector<std::size_t> offered_places_;  ///< the places add_place_births offered this step

  /// Standard deviation of a birth's position around its measurement or place.
  double birth_sigma(const SensorModel& sensor) const;
  /// A birth's density at `at`: that position with birth_sigma, zero velocity with the
  /// motion's velocity_sigma (adaptive births and place births alike).
  Gaussian birth_density(const SensorModel& sensor, const Vec2& at) const;
  /// The candidates at the places the first sensor of the tick sees, appended to births_.
  void add_place_births(const TeamScan& ts);
  /// After a step with the candidates `used`: learns the start of each birth track that
  /// reached existence 1/2, forgets the labels the belief no longer holds.
  void learn_places(const std::vector<BirthCandidate>& used);

  /// What one sensor's update adds to the step's summary.
  struct UpdateTally {
    int children = 0;
    double kept = 1.0;  ///< product of (1 - removed) over the groups
    int births_used = 0;
    int groups = 0;
  };
  /// One sensor's update after a prediction by `steps` (0: update only, no births used).
  /// The new birth candidates it makes (labels from `birth_offset` on) are appended to
  /// `next_births`, how unexplained their measurements are (1 - r_U(z)) to `next_unexplained`;
  /// step() gives them their existence. On a zero-likelihood scan the belief is left as it
  /// was and the error returned.
  Validation update(const Scan& scan, int steps, bool use_births, int birth_offset,
                    std::vector<BirthCandidate>& next_births, std::vector<double>& next_unexplained,
                    UpdateTally& tally, const std::atomic<bool>* cancel);
};

}  // namespace unisat
