#include "engine/planning/unisat_planner.h"

#include <algorithm>
#include <numeric>
#include <optional>

namespace unisat {
namespace {

/// The rollout predicted to every sample point at `points` (steps after planning, increasing)
/// and never observed: each point's component entropies and their sum. Every candidate's
/// rollout predicts the same way, so a component no observation of it changed has the same
/// entropy as here, and the posterior form's h(X_j | Z) is total[j] minus what the observed
/// components lost (BeliefRollout::reduction_from): the unobserved ones cost nothing.
struct Unseen {
  std::vector<int> points;
  std::vector<std::vector<double>> h;
  std::vector<double> total;

  Unseen(BeliefRollout b, std::vector<int> at) : points(std::move(at)) {
    int last = 0;
    for (int j : points) {
      b.predict(j - last);
      last = j;
      h.push_back(b.entropies());
      double sum = 0.0;
      for (double x : h.back()) sum += x;
      total.push_back(sum);
    }
  }
  /// The index of sample point `at`.
  std::size_t index(int at) const {
    return static_cast<std::size_t>(std::lower_bound(points.begin(), points.end(), at) - points.begin());
  }
  /// -h(X_at | Z) of `b` at sample point `at`: the posterior form's term.
  double posterior_term(BeliefRollout& b, int at) const {
    const std::size_t i = index(at);
    return -(total[i] - b.reduction_from(h[i]));
  }
};

std::vector<int> regular_points(int interval, int horizon) {
  std::vector<int> out;
  for (int j = interval; j <= horizon; j += interval) out.push_back(j);
  return out;
}

}  // namespace

UnisatPlanner::UnisatPlanner(const Mission& mission, const PlannerParams& params, UnisatCandidates candidates)
    : mission_(mission),
      params_(params),
      candidates_(candidates),
      agents_(agent_models(mission)),
      motion_(mission.motion),
      sensors_(sensor_models(mission)) {}

std::string UnisatPlanner::name() const {
  switch (candidates_) {
    case UnisatCandidates::Paper: return "unisat-paper";
    case UnisatCandidates::Tree: return "unisat-tree";
    case UnisatCandidates::Goals: break;
  }
  return "unisat";
}

UnisatReward UnisatPlanner::reward() const {
  if (params_.reward) return *params_.reward;
  return candidates_ == UnisatCandidates::Goals ? UnisatReward::PosteriorEntropy : UnisatReward::Information;
}

std::vector<PathCandidate> UnisatPlanner::goal_paths(const PlanRequest& req, int& horizon) const {
  const auto self = static_cast<std::size_t>(req.agent);
  const AgentModel& agent = agents_[self];
  const double step_m = agent.params().speed_mps * mission_.motion.dt;
  const double r_in = mission_.sensor_of(req.agent).r_in;
  const std::vector<Goal> goals = goal_candidates(*req.lmb, *req.estimates, mission_.prior, mission_.sensor_of(req.agent));
  int far = 0;
  for (const Goal& g : goals) far = std::max(far, steps_to(agent, mission_.motion.dt, req.agent_m, g.at_m));
  const int si = params_.sample_interval;
  horizon = std::max(params_.horizon, (far + params_.horizon + si - 1) / si * si);

  std::vector<PathCandidate> paths = straight_paths(agent, req.agent_m, params_.horizon);
  for (auto& p : paths) p.path = held(std::move(p.path), req.agent_m, horizon);
  for (const Goal& g : goals) {
    PathCandidate c;
    c.action = static_cast<Action>(paths.size());
    const bool orbit = g.kind == Goal::Kind::Area && g.spread_m > r_in / 2.0;
    c.name = g.name + (orbit ? ": orbit" : ": hover");
    c.straight = false;
    c.path = orbit ? orbit_path(mission_.workspace, req.agent_m, g.at_m, r_in, step_m, horizon)
                   : hover_path(mission_.workspace, req.agent_m, g.at_m, step_m, horizon);
    paths.push_back(std::move(c));
  }
  return paths;
}

PlanResult UnisatPlanner::plan(const PlanRequest& req, const std::atomic<bool>* cancel) {
  const auto self = static_cast<std::size_t>(req.agent);
  const BeliefRollout start = rollout_from(req, mission_, motion_, sensors_[self]);
  if (candidates_ == UnisatCandidates::Tree) return plan_tree(req, start, cancel);
  int horizon = params_.horizon;
  std::vector<PathCandidate> paths = candidates_ == UnisatCandidates::Goals
                                         ? goal_paths(req, horizon)
                                         : straight_paths(agents_[self], req.agent_m, params_.horizon);
  const bool posterior = reward() == UnisatReward::PosteriorEntropy;
  std::optional<Unseen> unseen;
  if (posterior) unseen.emplace(start, regular_points(params_.sample_interval, horizon));
  const auto evaluator = [&]() -> PointEvaluator {
    return [&, b = start](PlanCandidate& c, const Vec2& u, int steps, int at) mutable {
      b.predict(steps);
      const double reduction = observe_team(b, req, u, at, sensors_);
      c.value += posterior ? unseen->posterior_term(b, at) : reduction;
    };
  };
  PlanResult res = evaluate_paths(std::move(paths), horizon, params_, cancel, evaluator);
  res.best = argmax(res.candidates);
  return res;
}

PlanResult UnisatPlanner::plan_tree(const PlanRequest& req, const BeliefRollout& start,
                                    const std::atomic<bool>* cancel) const {
  const auto self = static_cast<std::size_t>(req.agent);
  const AgentModel& agent = agents_[self];
  const bool posterior = reward() == UnisatReward::PosteriorEntropy;
  const int H = params_.horizon, si = params_.sample_interval;
  struct Node {
    std::vector<Vec2> path;
    std::string name;
    double value = 0.0;
    BeliefRollout belief;
    int at = 0;  ///< the step its belief is predicted to
  };
  // The sample points of every level: si, 2 si, ... within each segment of H steps.
  std::vector<int> points;
  for (int depth = 0; depth < params_.tree_depth; ++depth)
    for (int j = depth * H + si; j <= depth * H + H; j += si) points.push_back(j);
  std::optional<Unseen> unseen;
  if (posterior) unseen.emplace(start, points);
  std::vector<Node> level{Node{{}, "", 0.0, start, 0}};
  std::vector<Node> children;
  for (int depth = 0; depth < params_.tree_depth; ++depth) {
    const int nh = agent.num_actions();
    children.clear();
    children.reserve(level.size() * static_cast<std::size_t>(nh));
    for (const Node& n : level)
      for (int a = 0; a < nh; ++a) {
        const Vec2 from = n.path.empty() ? req.agent_m : n.path.back();
        Node c{n.path, n.name.empty() ? agent.action_name(a) : n.name + ", " + agent.action_name(a), n.value, n.belief,
               n.at};
        const std::vector<Vec2> seg = agent.trajectory(from, a, H);
        c.path.insert(c.path.end(), seg.begin(), seg.end());
        children.push_back(std::move(c));
      }
    std::atomic<bool> stopped{false};
    const int offset = depth * H;
    parallel_for(static_cast<int>(children.size()), params_.threads, [&](int k) {
      Node& c = children[static_cast<std::size_t>(k)];
      for (int j = offset + si; j <= offset + H; j += si) {
        if (cancel && cancel->load(std::memory_order_relaxed)) {
          stopped = true;
          return;
        }
        c.belief.predict(j - c.at);
        c.at = j;
        const double reduction = observe_team(c.belief, req, c.path[static_cast<std::size_t>(j - 1)], j, sensors_);
        c.value += posterior ? unseen->posterior_term(c.belief, j) : reduction;
      }
    });
    if (stopped) return PlanResult{PlanStatus::Cancelled, 0, {}};
    if (depth + 1 == params_.tree_depth) break;
    // Keep the best `tree_beam` prefixes (the first on ties) for the next segment.
    std::vector<std::size_t> order(children.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return children[x].value > children[y].value; });
    level.clear();
    for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < params_.tree_beam; ++i)
      level.push_back(std::move(children[order[i]]));
  }
  PlanResult res;
  for (std::size_t k = 0; k < children.size(); ++k) {
    PlanCandidate c;
    c.action = static_cast<Action>(k);
    c.straight = false;
    c.value = children[k].value;
    c.path = std::move(children[k].path);
    c.name = std::move(children[k].name);
    res.candidates.push_back(std::move(c));
  }
  res.best = argmax(res.candidates);
  return res;
}

}  // namespace unisat
