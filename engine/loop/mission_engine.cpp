#include "engine/loop/mission_engine.h"

#include <algorithm>
#include <cassert>
#include <chrono>

#include "engine/belief/entropy.h"
#include "engine/core/cancel.h"
#include "engine/belief/estimator.h"

namespace unisat {

std::uint64_t filter_seed(std::uint64_t mission_seed) { return Rng(mission_seed).split(2).next_u64(); }

namespace {

Glmb empty_belief() {
  Glmb g;
  g.hyps.push_back(Hypothesis{{}, 0.0});
  return g;
}

}  // namespace

MissionEngine::MissionEngine(const Mission& mission, const std::string& planner, const PlannerParams& params,
                             std::uint64_t seed)
    : mission_(mission), params_(params) {
  assert(!mission.validate());
  if (planner == "multiobjective" || planner == "multiobjective-informed") {
    filter_ = std::make_unique<GlmbFilter>(mission_, empty_belief(), filter_seed(seed));
    assessment_ = std::make_unique<GlmbFilter>(mission_, Rng(seed).split(6).next_u64());
  } else
    filter_ = std::make_unique<GlmbFilter>(mission_, filter_seed(seed));
  planner_ = make_planner(planner, mission_, params, Rng(seed).split(3).next_u64());
  assert(planner_);
  agents_.resize(mission_.agents.size());
  for (std::size_t i = 0; i < agents_.size(); ++i) agents_[i].agent_m = agents_[i].planned_from = mission_.agents[i].start_m;
}

std::optional<PlanOutlook> MissionEngine::outlook_of(const PlanRequest& req, const std::atomic<bool>* cancel) const {
  std::vector<std::vector<Vec2>> paths;
  bool any = false;
  for (const auto& a : agents_) {
    paths.push_back(a.silent ? std::vector<Vec2>{} : chosen_path(a.plan));
    any = any || !paths.back().empty();
  }
  if (!any) return std::nullopt;
  if (!assessment_) return plan_outlook(req, paths, mission_, params_, cancel);
  // The baselines: the same path over the assessment belief.
  const Lmb lmb = to_lmb(assessment_->belief());
  const std::vector<Estimate> est = estimate(assessment_->belief(), lmb);
  PlanRequest a = req;
  a.lmb = &lmb;
  a.estimates = &est;
  return plan_outlook(a, paths, mission_, params_, cancel);
}

Validation MissionEngine::step(const Scan& scan, EngineStep& out, const std::atomic<bool>* cancel) {
  if (auto e = scan.validate()) return e;
  if (auto e = step(TeamScan::of(scan), out, cancel)) return as_scan_error(*e);
  return std::nullopt;
}

Vec2 next_position(const AgentStep& a, int planned_at, int t, const AgentModel& model) {
  const std::vector<Vec2>& path = chosen_path(a.plan);
  const int k = t - planned_at;
  if (k >= 0 && k < static_cast<int>(path.size())) return path[static_cast<std::size_t>(k)];
  const bool straight = a.plan.candidates.empty() || a.plan.candidates[static_cast<std::size_t>(a.plan.best)].straight;
  if (straight && a.action >= 0 && a.action < model.num_actions()) return model.step(a.agent_m, a.action);
  return path.empty() ? a.agent_m : path.back();
}

Validation MissionEngine::step(const TeamScan& scan, EngineStep& out, const std::atomic<bool>* cancel) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const auto f0 = Clock::now();
  if (auto e = filter_->step(scan, nullptr, cancel)) return e;
  if (assessment_) (void)assessment_->step(scan, nullptr, cancel);  // the same scan: valid for both
  last_t_ = scan.t;
  for (auto& a : agents_) a.scanned = false;
  for (const Scan& s : scan.scans) {
    planner_->observe(s);
    AgentStep& a = agents_[static_cast<std::size_t>(s.agent)];
    a.agent_m = s.agent_m;
    a.scanned = true;
    a.last_scan_t = scan.t;
  }
  for (const AgentPose& p : scan.poses) agents_[static_cast<std::size_t>(p.agent)].agent_m = p.agent_m;  // no filter update
  out = EngineStep{};
  out.t = scan.t;
  out.lmb = to_lmb(filter_->belief());
  out.estimates = estimate(filter_->belief(), out.lmb);
  out.cardinality = filter_->belief().cardinality();
  out.entropy = lmb_entropy(out.lmb, EntropyParams::of(mission_.filter));
  out.hypotheses = filter_->belief().hypotheses();
  const GlmbFilter& readout = assessment_ ? *assessment_ : *filter_;
  out.search = search_status(readout.belief(), mission_.prior);
  if (auto r = stop_reason(mission_.stop, out.search)) out.stop = *r + " at tick " + std::to_string(scan.t);
  stop_ = out.stop;
  out.filter_seconds = seconds_since(f0);
  if (scan.t % planner_->replan_interval() == 0) {
    PlanRequest req;
    req.t = scan.t;
    req.lmb = &out.lmb;
    req.estimates = &out.estimates;
    std::vector<Vec2> positions;
    std::vector<bool> counted;
    const int interval = params_.replan_interval;  // the same window whatever the planner (validated >= 1)
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      AgentStep& a = agents_[i];
      positions.push_back(a.agent_m);
      const bool lost = std::find(scan.link_lost.begin(), scan.link_lost.end(), static_cast<int>(i)) != scan.link_lost.end();
      a.silent = agents_.size() > 1 && (lost || a.last_scan_t < 0 || a.last_scan_t <= scan.t - interval);
      counted.push_back(!a.silent);
    }
    const auto p0 = Clock::now();
    TeamPlanResult p = plan_team(*planner_, req, positions, params_.team_rounds, cancel, counted);
    out.plan_seconds = seconds_since(p0);
    if (p.status == PlanStatus::Cancelled) throw Cancelled();
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      agents_[i].plan = std::move(p.agents[i]);
      const PlanResult& pl = agents_[i].plan;
      agents_[i].action = pl.candidates.empty() ? 0 : pl.candidates[static_cast<std::size_t>(pl.best)].action;
      agents_[i].planned_from = agents_[i].agent_m;
    }
    planned_at_ = scan.t;
    plan_rounds_ = p.rounds;
    out.replanned = true;
    req.agent_m = positions.front();
    outlook_ = outlook_of(req, cancel);
  }
  out.agents = agents_;
  out.planned_at = planned_at_;
  out.plan_rounds = plan_rounds_;
  out.outlook = outlook_;
  return std::nullopt;
}

}  // namespace unisat
