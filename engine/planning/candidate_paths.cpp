#include "engine/planning/candidate_paths.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace unisat {
namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
  return i;
}

/// Keeps the `n` first goals by `before` (a stable choice), in their original order.
template <class Before>
void keep_first(std::vector<Goal>& goals, int n, Before before) {
  if (static_cast<int>(goals.size()) <= n) return;
  std::vector<std::size_t> order(goals.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return before(goals[a], goals[b]); });
  std::vector<char> keep(goals.size(), 0);
  for (int i = 0; i < std::max(n, 0); ++i) keep[order[static_cast<std::size_t>(i)]] = 1;
  std::vector<Goal> out;
  for (std::size_t i = 0; i < goals.size(); ++i)
    if (keep[i]) out.push_back(std::move(goals[i]));
  goals = std::move(out);
}

/// One step of `step_m` from p towards q (onto q when it is nearer).
Vec2 toward(const Vec2& p, const Vec2& q, double step_m) {
  const Vec2 d = q - p;
  const double n = d.norm();
  return n <= step_m ? q : Vec2(p + d * (step_m / n));
}

}  // namespace

std::vector<Goal> goal_candidates(const Lmb& lmb, const std::vector<Estimate>& estimates,
                                  const PopulationPrior& prior, const SensorParams& sensor,
                                  const GoalParams& params) {
  std::vector<Goal> out;
  // Areas: the unfound mass of each prior cluster's labels and its centre.
  const std::size_t nc = prior.clusters.size();
  std::vector<double> mass(nc, 0.0), second(nc, 0.0);  // mass, and its sum of m <|x|^2>
  std::vector<Vec2> centre(nc, Vec2::Zero());
  for (const auto& c : lmb.components) {
    if (c.label.kind != Label::Kind::Prior || !c.cloud || !(c.smc_weight > 0.0)) continue;
    const auto k = static_cast<std::size_t>(c.label.a);
    if (k >= nc) continue;
    const double m = c.r * c.smc_weight;
    const ParticleCloud& p = *c.cloud;
    Vec2 mean = Vec2::Zero();
    double sq = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double w = std::exp(p.log_w[i]);
      mean += w * Vec2(p.px[i], p.py[i]);
      sq += w * (p.px[i] * p.px[i] + p.py[i] * p.py[i]);
    }
    mass[k] += m;
    centre[k] += m * mean;
    second[k] += m * sq;
  }
  std::vector<Goal> areas;
  for (std::size_t k = 0; k < nc; ++k) {
    if (!(mass[k] >= params.min_area_mass)) continue;
    const Vec2 at = centre[k] / mass[k];
    const double var = std::max(0.0, second[k] / mass[k] - at.squaredNorm()) / 2.0;
    areas.push_back(Goal{Goal::Kind::Area, static_cast<int>(k), prior.clusters[k].name, at, mass[k], std::sqrt(var)});
  }
  keep_first(areas, params.max_areas, [](const Goal& a, const Goal& b) { return a.mass > b.mass; });
  out = std::move(areas);
  // Groups of found tracks: single linkage within the grouping distance.
  std::vector<Vec2> found;
  for (const auto& e : estimates)
    if (e.kind == TrackKind::Gm) found.push_back(e.moments.pos_mean());
  const double link = params.group_distance_m > 0.0 ? params.group_distance_m : 2.0 * sensor.r_in;
  std::vector<int> parent(found.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < found.size(); ++i)
    for (std::size_t j = i + 1; j < found.size(); ++j)
      if ((found[i] - found[j]).norm() <= link) {
        const int a = find_root(parent, static_cast<int>(i)), b = find_root(parent, static_cast<int>(j));
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
  std::vector<int> group_of(found.size(), -1);
  std::vector<Goal> groups;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto root = static_cast<std::size_t>(find_root(parent, static_cast<int>(i)));
    if (group_of[root] < 0) {
      group_of[root] = static_cast<int>(groups.size());
      Goal g;
      g.kind = Goal::Kind::Tracks;
      g.index = group_of[root];
      g.name = "found " + std::to_string(g.index + 1);
      groups.push_back(g);
    }
    Goal& g = groups[static_cast<std::size_t>(group_of[root])];
    g.at_m += found[i];
    g.mass += 1.0;
  }
  for (Goal& g : groups) g.at_m /= g.mass;
  for (std::size_t i = 0; i < found.size(); ++i) {
    Goal& g = groups[static_cast<std::size_t>(group_of[static_cast<std::size_t>(find_root(parent, static_cast<int>(i)))])];
    g.spread_m = std::max(g.spread_m, (found[i] - g.at_m).norm());
  }
  keep_first(groups, params.max_track_groups, [](const Goal& a, const Goal& b) { return a.mass > b.mass; });
  for (Goal& g : groups) out.push_back(std::move(g));
  return out;
}

int steps_to(const AgentModel& agent, double dt_s, const Vec2& from, const Vec2& to) {
  const double step = agent.params().speed_mps * dt_s;
  if (!(step > 0.0)) return 0;
  return static_cast<int>(std::ceil((to - from).norm() / step - 1e-9));
}

std::vector<Vec2> held(std::vector<Vec2> path, const Vec2& start, int steps) {
  const Vec2 last = path.empty() ? start : path.back();
  if (static_cast<int>(path.size()) < steps) path.resize(static_cast<std::size_t>(steps), last);
  return path;
}

std::vector<Vec2> hover_path(const Workspace& ws, const Vec2& start, const Vec2& goal, double step_m, int steps) {
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  const Vec2 target = ws.clamp(goal);
  Vec2 p = start;
  for (int i = 0; i < steps; ++i) {
    if (step_m > 0.0) p = toward(p, target, step_m);
    out.push_back(p);
  }
  return out;
}

std::vector<Vec2> orbit_path(const Workspace& ws, const Vec2& start, const Vec2& goal, double radius_m,
                             double step_m, int steps) {
  if (!(radius_m > 0.0) || !(step_m > 0.0)) return hover_path(ws, start, goal, step_m, steps);
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  const Vec2 away = start - goal;
  const Vec2 u = away.norm() > 0.0 ? Vec2(away / away.norm()) : Vec2(1.0, 0.0);
  const Vec2 entry = goal + radius_m * u;
  Vec2 p = start;
  bool circling = false;
  double theta = std::atan2(u.y(), u.x());
  const double dtheta = step_m / radius_m;  // an arc of step_m per step
  for (int i = 0; i < steps; ++i) {
    if (!circling) {
      p = toward(p, entry, step_m);
      circling = p == entry;
      out.push_back(ws.clamp(p));
      continue;
    }
    theta += dtheta;
    p = goal + radius_m * Vec2(std::cos(theta), std::sin(theta));
    out.push_back(ws.clamp(p));
  }
  return out;
}

}  // namespace unisat
