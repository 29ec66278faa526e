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
    for (std::size_t i = 0; i < m.agents.size(); ++i) {
      Rng r = i == 0 ? root.split(4) : root.split(4).split(i);
      m.agents[i].start_m = m.workspace.sample_uniform(r);
    }
  }
  return m;
}

namespace {

/// Whether the plan just made keeps the agent where it is over the `interval` steps it flies
/// (every point less than one step's flight, `step_m`, from where it planned from): the paper's
/// "stay", or a path that hovers where it already is. A path that flies a whole step never
/// hovers, even when its planner replans after every step (the lawnmower: its one point is a
/// whole step_m away, which an earlier `> step_m` counted as a hover). What the study's stay
/// share counts.
constexpr double kWholeStep = 1.0 - 1e-9;  // a straight step's length, to its rounding

bool hovers(const AgentStep& a, double step_m, int interval) {
  const std::vector<Vec2>& path = chosen_path(a.plan);
  if (a.action == 0 && (a.plan.candidates.empty() || a.plan.candidates.front().straight)) return true;
  const std::size_t n = std::min<std::size_t>(path.size(), static_cast<std::size_t>(std::max(interval, 1)));
  for (std::size_t k = 0; k < n; ++k)
    if ((path[k] - a.planned_from).norm() >= kWholeStep * step_m) return false;
  return n > 0;
}

}  // namespace

Simulation::Simulation(const SimulationSetup& setup)
    : setup_(setup),
      mission_(resolve_mission(setup, truth_prior_)),
      motion_(setup.scenario.world_motion()),
      world_survival_(setup.scenario.world_survival()),
      sensors_(sensor_models(mission_)),
      agents_(unisat::agent_models(mission_)),
      truth_rng_(Rng(setup.seed).split(0)),
      duration_(mission_.duration_steps),
      ospa_(setup.ospa),
      ospa_other_(setup.ospa) {
  assert(!setup.validate());
  for (std::size_t i = 0; i < mission_.agents.size(); ++i) {
    sensor_rngs_.push_back(i == 0 ? Rng(setup.seed).split(1) : Rng(setup.seed).split(1).split(i));
    positions_.push_back(mission_.agents[i].start_m);
  }
  engine_ = std::make_unique<MissionEngine>(mission_, setup.planner, setup.planner_params, setup.seed);
  objects_ = draw_truth(truth_prior_, motion_, mission_.workspace, truth_rng_);
}

const StepRecord& Simulation::step(const std::atomic<bool>* cancel) {
  assert(!done());
  StepRecord rec;
  rec.t = t_;
  if (t_ > 0) {
    deaths_ += apply_survival(objects_, world_survival_, truth_rng_);
    move_truth(objects_, motion_, mission_.workspace, truth_rng_);
    for (std::size_t i = 0; i < agents_.size(); ++i)
      positions_[i] = next_position(engine_step_.agents[i], engine_step_.planned_at, t_ - 1, agents_[i]);
  }
  rec.scans.t = t_;
  const std::vector<Vec2> truth_m = positions(objects_);
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Scan s = simulate_scan(t_, positions_[i], truth_m, sensors_[i], sensor_rngs_[i]).scan;
    s.agent = static_cast<int>(i);
    rec.scans.scans.push_back(std::move(s));
  }
  [[maybe_unused]] const auto err = engine_->step(rec.scans, engine_step_, cancel);
  assert(!err);
  rec.estimates = engine_step_.estimates;
  rec.cardinality = engine_step_.cardinality;
  rec.entropy = engine_step_.entropy;
  rec.hypotheses = engine_step_.hypotheses;
  rec.replanned = engine_step_.replanned;
  rec.agents = engine_step_.agents;
  rec.truth = objects_;
  rec.search = engine_step_.search;
  if (t90_ < 0 && rec.search.p_all_found >= 0.9) t90_ = t_;
  if (t95_ < 0 && rec.search.p_all_found >= 0.95) t95_ = t_;
  if (engine_step_.stop) stop_ = *engine_step_.stop;

  if (rec.replanned) {
    ++plans_;
    for (std::size_t i = 0; i < rec.agents.size(); ++i) {
      const double step_m = agents_[i].params().speed_mps * mission_.motion.dt;
      stays_ += hovers(rec.agents[i], step_m, engine_->planner().replan_interval()) ? 1 : 0;
    }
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
  s.p_all_found_final = t_ > 0 ? last_.search.p_all_found : 0.0;
  s.stop = stop_;
  s.stay_fraction = plans_ > 0 ? static_cast<double>(stays_) / (plans_ * static_cast<double>(agents_.size())) : 0.0;
  for (const auto& e : last_.estimates) s.found += e.kind == TrackKind::Gm ? 1 : 0;
  s.truth = static_cast<int>(objects_.size());
  s.truth_died = deaths_;
  return s;
}

}  // namespace unisat
