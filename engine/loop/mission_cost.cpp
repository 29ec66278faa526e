#include "engine/loop/mission_cost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/planning/candidate_paths.h"

namespace unisat {
namespace {

bool is_multiobjective(const std::string& planner) {
  return planner == "multiobjective" || planner == "multiobjective-informed";
}

/// "2.0e9", "1.5e6", "4.1e4": one decimal, the exponent without sign or zeros.
std::string sci(double x) {
  if (!(x > 0)) return "0";
  int e = static_cast<int>(std::floor(std::log10(x)));
  double m = x / std::pow(10.0, e);
  if (std::round(m * 10) >= 100) {  // 9.96 rounds to 10.0
    m /= 10;
    ++e;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1fe%d", m, e);
  return buf;
}

std::string count(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

}  // namespace

MissionCost mission_cost(const Scenario& s, const std::string& planner, const PlannerParams& p,
                         std::size_t stored_particles) {
  const Mission& m = s.mission;
  MissionCost c;
  const double n_per_label = m.filter.particles;
  const double h_max = m.filter.max_hypotheses;
  double hyp_bytes = 0;
  if (s.random_clusters) {
    const double n = s.random_clusters->max_cardinality, k = std::min(n + 1, h_max);
    c.labels = s.random_clusters->max_clusters * n;
    c.hypotheses = s.random_clusters->max_clusters * k;
    hyp_bytes = c.hypotheses * (CostBudget::kHypothesisBytes + 4.0 * n);
  } else {
    for (const auto& cl : m.prior.clusters) {
      const double n = cl.max_cardinality();
      double k = 0;
      for (double r : cl.cardinality) k += r > 0.0 ? 1 : 0;
      k = std::min(k, h_max);
      c.labels += n;
      c.hypotheses += k;
      hyp_bytes += k * (CostBudget::kHypothesisBytes + 4.0 * n);
    }
  }
  const bool mo = is_multiobjective(planner);
  c.particles = mo ? 0.0 : c.labels * n_per_label;
  const bool goals = planner == "unisat", tree = planner == "unisat-tree";
  const bool rolls_out = goals || tree || planner == "unisat-paper" || mo;
  const double team = m.team_size();
  const double segment_points = std::floor(static_cast<double>(p.horizon) / p.sample_interval);
  // The goal-directed planner's common horizon is at most the flight across the workspace's
  // diagonal (at the slowest aircraft's speed) plus H, rounded up to a sample interval.
  double horizon = p.horizon;
  if (goals) {
    const Workspace::Bounds wb = m.workspace.bounds();
    double slowest = 0;
    for (const auto& a : m.agents) slowest = slowest > 0 ? std::min(slowest, a.speed_mps) : a.speed_mps;
    const double step = slowest * m.motion.dt;
    const double far = step > 0 ? std::ceil(std::hypot(wb.x_max - wb.x_min, wb.y_max - wb.y_min) / step) : 0.0;
    horizon = std::ceil((far + p.horizon) / p.sample_interval) * p.sample_interval;
  }
  const GoalParams gp;
  const double areas = std::min<double>(gp.max_areas, s.random_clusters ? s.random_clusters->max_clusters
                                                                         : static_cast<double>(m.prior.clusters.size()));
  // Candidates scored per agent and round: the 13 (headings + 1); for "unisat" also one per area
  // and per group of found tracks (their caps); for the tree every segment's rollout, the first
  // level's and beam x (headings + 1) at each later one, each over one segment's sample points.
  double per_round = 0, leaves = 0;
  for (const auto& a : m.agents) {
    const double n = a.headings + 1;
    per_round += goals ? n + areas + gp.max_track_groups : tree ? n * (1 + p.tree_beam * (p.tree_depth - 1.0)) : n;
    leaves += tree ? n * std::min<double>(p.tree_beam, n) : goals ? n + areas + gp.max_track_groups : n;
  }
  c.candidates = per_round * (team > 1 && rolls_out ? p.team_rounds : 1);
  c.sample_points = goals ? std::floor(horizon / p.sample_interval) : segment_points;
  const double path_steps = tree ? p.tree_depth * static_cast<double>(p.horizon) : horizon;
  double cells = 0;
  if (mo)
    cells = std::ceil(m.workspace.width_m / p.grid_cell_m) * std::ceil(m.workspace.height_m / p.grid_cell_m);
  c.plan_work = rolls_out ? c.candidates * c.sample_points * team * (c.particles + cells) : 0.0;
  const double stored = std::min(static_cast<double>(stored_particles), n_per_label);
  const double labels_in_tick = mo ? 0.0 : c.labels;
  const double path_points = rolls_out ? leaves * (std::floor(path_steps / p.sample_interval) + 2) + team * path_steps
                                       : team * p.horizon;
  c.tick_path_bytes = path_points * CostBudget::kTickPointBytes;
  c.tick_bytes = CostBudget::kTickFixedBytes +
                 labels_in_tick * (CostBudget::kTickLabelBytes + stored * CostBudget::kSampleBytes) + c.tick_path_bytes;
  c.memory_bytes = CostBudget::kBaseBytes + c.particles * CostBudget::kParticleBytes + hyp_bytes +
                   CostBudget::kTickCopies * c.tick_bytes;
  return c;
}

Validation check_cost(const MissionCost& c, const Scenario& s, const PlannerParams& p, const CostBudget& b) {
  const Mission& m = s.mission;
  const std::string clusters = s.random_clusters ? "/random_clusters" : "/clusters";
  if (c.particles > b.particles) {
    // More particles per label than the default (1000) is the first thing to lower.
    const std::string at = m.filter.particles > 1000 ? "/filter/particles" : clusters;
    return ParamError{at, "needs " + sci(c.particles) + " particles (" + count(c.labels) + " labels x " +
                              count(m.filter.particles) + " per label); the budget is " + sci(b.particles) +
                              " (--max-particles)"};
  }
  if (c.hypotheses > b.hypotheses)
    return ParamError{clusters, "needs " + sci(c.hypotheses) + " initial hypotheses (one per possible count of each cluster, at most filter.max_hypotheses each); the budget is " +
                                    sci(b.hypotheses) + " (--max-hypotheses)"};
  if (c.plan_work > b.plan_work) {
    // The factor furthest above its default (13 candidates, 4 sample points) is named.
    const double over_candidates = c.candidates / 13.0, over_samples = c.sample_points / 4.0;
    std::string at = "/filter/particles";
    if (over_candidates >= over_samples && over_candidates > 1.0) at = "/agent/headings";
    else if (over_samples > 1.0) at = p.sample_interval < 10 ? "/planner_params/sample_interval" : "/planner_params/horizon";
    return ParamError{at, "needs " + sci(c.plan_work) + " particle evaluations per plan (" + count(c.candidates) +
                              " candidates x " + count(c.sample_points) + " sample points x " +
                              sci(c.plan_work / std::max(1.0, c.candidates * c.sample_points)) +
                              " particles or cells); the budget is " + sci(b.plan_work) + " (--max-plan-work)"};
  }
  if (c.tick_bytes > b.tick_bytes) {
    const std::string at = c.tick_path_bytes > c.tick_bytes / 2 ? "/planner_params/horizon" : clusters;
    return ParamError{at, "needs " + sci(c.tick_bytes) + " bytes stored per tick; the budget is " + sci(b.tick_bytes) +
                              " (--max-tick-kb)"};
  }
  return std::nullopt;
}

}  // namespace unisat
