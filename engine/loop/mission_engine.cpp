#include "engine/loop/mission_engine.h"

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
    : mission_(mission) {
  assert(!mission.validate());
  if (planner == "multiobjective" || planner == "multiobjective-informed")
    filter_ = std::make_unique<GlmbFilter>(mission_, empty_belief(), filter_seed(seed));
  else
    filter_ = std::make_unique<GlmbFilter>(mission_, filter_seed(seed));
  planner_ = make_planner(planner, mission_, params, Rng(seed).split(3).next_u64());
  assert(planner_);
}

Validation MissionEngine::step(const Scan& scan, EngineStep& out, const std::atomic<bool>* cancel) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const auto f0 = Clock::now();
  if (auto e = filter_->step(scan, nullptr, cancel)) return e;
  last_t_ = scan.t;
  planner_->observe(scan);
  out = EngineStep{};
  out.t = scan.t;
  out.agent_m = scan.agent_m;
  out.lmb = to_lmb(filter_->belief());
  out.estimates = estimate(filter_->belief(), out.lmb);
  out.cardinality = filter_->belief().cardinality();
  out.entropy = lmb_entropy(out.lmb, EntropyParams::of(mission_.filter));
  out.hypotheses = filter_->belief().hypotheses();
  out.filter_seconds = seconds_since(f0);
  if (scan.t % planner_->replan_interval() == 0) {
    PlanRequest req;
    req.t = scan.t;
    req.agent_m = scan.agent_m;
    req.lmb = &out.lmb;
    req.estimates = &out.estimates;
    const auto p0 = Clock::now();
    PlanResult p = planner_->plan(req, cancel);
    out.plan_seconds = seconds_since(p0);
    if (p.status == PlanStatus::Cancelled) throw Cancelled();
    plan_ = std::move(p);
    action_ = plan_.best;
    planned_at_ = scan.t;
    planned_from_ = scan.agent_m;
    out.replanned = true;
  }
  out.action = action_;
  out.plan = plan_;
  out.planned_at = planned_at_;
  out.planned_from = planned_from_;
  return std::nullopt;
}

}  // namespace unisat
