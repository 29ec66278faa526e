#include "engine/simulation/simulation.h"

#include <cassert>

namespace unisat {

Validation SimulationSetup::validate() const {
  if (auto e = scenario.validate()) return e;
  if (auto e = planner_params.validate()) return e->prefixed("/planner_params");
  if (auto e = ospa.validate()) return e->prefixed("/ospa");
  const auto& names = planner_names();
  if (std::find(names.begin(), names.end(), planner) == names.end())
    return ParamError{"/planner", "must be one of " + planner_names_text()};
  return std::nullopt;
}

namespace {

Mission resolve_mission(const SimulationSetup& s, PopulationPrior& truth) {
  Mission m = s.scenario.mission;
  const Rng root(s.seed);
  if (s.scenario.random_clusters) {
    Rng r = root.split(5);
    m.prior = s.scenario.random_clusters->draw(m.workspace, r);
    truth = m.prior;
  } else {
    truth = s.scenario.truth;
  }
  if (s.scenario.random_start) {
    Rng r = root.split(4);
    m.agent.start_m = m.workspace.sample_uniform(r);
  }
  return m;
}

}  // namespace

Simulation::Simulation(const SimulationSetup& setup)
    : setup_(setup),
      mission_(resolve_mission(setup, truth_prior_)),
      motion_(mission_.motion),
      sensor_(mission_.sensor),
      agent_(mission_.agent, mission_.workspace, mission_.motion.dt),
      truth_rng_(Rng(setup.seed).split(0)),
      sensor_rng_(Rng(setup.seed).split(1)),
      agent_pos_(mission_.agent.start_m),
      duration_(mission_.duration_steps),
      ospa_(setup.ospa),
      ospa_other_(setup.ospa) {
  assert(!setup.validate());
  engine_ = std::make_unique<MissionEngine>(mission_, setup.planner, setup.planner_params, setup.seed);
  objects_ = draw_truth(truth_prior_, motion_, mission_.workspace, truth_rng_);
}

const StepRecord& Simulation::step(const std::atomic<bool>* cancel) {
  assert(!done());
  StepRecord rec;
  rec.t = t_;
  if (t_ > 0) {
    move_truth(objects_, motion_, mission_.workspace, truth_rng_);
    agent_pos_ = agent_.step(agent_pos_, action_);
  }
  rec.agent_m = agent_pos_;
  rec.scan = simulate_scan(t_, agent_pos_, positions(objects_), sensor_, sensor_rng_).scan;
  [[maybe_unused]] const auto err = engine_->step(rec.scan, engine_step_, cancel);
  assert(!err);
  rec.estimates = engine_step_.estimates;
  rec.cardinality = engine_step_.cardinality;
  rec.entropy = engine_step_.entropy;
  rec.hypotheses = engine_step_.hypotheses;
  rec.replanned = engine_step_.replanned;
  action_ = engine_step_.action;
  rec.action = action_;
  rec.plan = engine_step_.plan;
  rec.truth = objects_;
  rec.search = engine_step_.search;
  if (t90_ < 0 && rec.search.p_all_found >= 0.9) t90_ = t_;
  if (t95_ < 0 && rec.search.p_all_found >= 0.95) t95_ = t_;
  if (engine_step_.stop) stop_ = *engine_step_.stop;

  if (rec.replanned) {
    ++plans_;
    stays_ += rec.action == 0 ? 1 : 0;
  }

  std::vector<std::pair<std::string, Vec2>> truth_pts, est_pts, other_pts;
  for (const auto& o : objects_) truth_pts.emplace_back(std::to_string(o.id), o.pos());
  for (const auto& e : rec.estimates) {
    const bool in_primary = setup_.ospa_tracks == OspaTracks::All || e.kind == TrackKind::Gm;
    const bool in_other = setup_.ospa_tracks == OspaTracks::Found || e.kind == TrackKind::Gm;
    if (in_primary) est_pts.emplace_back(e.label.str(), e.moments.pos_mean());
    if (in_other) other_pts.emplace_back(e.label.str(), e.moments.pos_mean());
  }
  ospa_.add_step(t_, truth_pts, est_pts);
  ospa_other_.add_step(t_, truth_pts, other_pts);
  rec.ospa2 = ospa_.value();
  curve_.push_back(rec.ospa2);
  ++t_;
  last_ = std::move(rec);
  return last_;
}

SimulationSummary Simulation::summary() const {
  SimulationSummary s;
  s.steps = t_;
  s.ospa2_curve = curve_;
  if (!curve_.empty()) {
    s.ospa2_final = curve_.back();
    double sum = 0.0;
    for (double v : curve_) sum += v;
    s.ospa2_mean = sum / static_cast<double>(curve_.size());
  }
  const double other = t_ > 0 ? ospa_other_.value() : 0.0;
  s.ospa2_all_final = setup_.ospa_tracks == OspaTracks::All ? s.ospa2_final : other;
  s.ospa2_found_final = setup_.ospa_tracks == OspaTracks::Found ? s.ospa2_final : other;
  s.plans = plans_;
  s.t_all_found_90 = t90_;
  s.t_all_found_95 = t95_;
  s.stop = stop_;
  s.stay_fraction = plans_ > 0 ? static_cast<double>(stays_) / plans_ : 0.0;
  for (const auto& e : last_.estimates) s.found += e.kind == TrackKind::Gm ? 1 : 0;
  s.truth = static_cast<int>(objects_.size());
  return s;
}

}  // namespace unisat
