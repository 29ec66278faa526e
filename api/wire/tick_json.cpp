#include "api/wire/tick_json.h"

#include <bit>
#include <cstdint>
#include <cstring>

#include "api/wire/belief_json.h"
#include "api/wire/search_json.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;

static_assert(std::endian::native == std::endian::little, "particle blobs are little-endian float32");

json point(const Vec2& p) { return json::array({p.x(), p.y()}); }

/// Whether `p` lies on the segment a-b, within a micrometre (far below what a map shows).
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  constexpr double kEps = 1e-6;
  const Vec2 ab = b - a, ap = p - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0.0) return ap.norm() <= kEps;
  const double u = ap.dot(ab) / len2;
  if (u < 0.0 || u > 1.0) return false;
  return (ap - u * ab).norm() <= kEps;
}

/// The polyline through `pts` with the points it does not need: a point equal to the one
/// before, or on the straight segment between its neighbours. Drawn, it is the same line.
std::vector<Vec2> corners(const std::vector<Vec2>& pts) {
  std::vector<Vec2> out;
  for (const Vec2& p : pts) {
    if (!out.empty() && out.back() == p) continue;
    if (out.size() >= 2 && on_segment(out[out.size() - 2], p, out.back())) out.back() = p;
    else out.push_back(p);
  }
  return out;
}

json plan_json(const TickContext& ctx, const AgentModel& agent, const PlanResult& plan, int planned_at,
               const Vec2& from, const std::optional<PlanOutlook>& outlook) {
  json cands = json::array();
  json waypoints = json::array();
  for (const auto& c : plan.candidates) {
    // From the planning point through every sample point (steps k * interval) to the end,
    // without the points the drawn line does not need (a hover's repeats, a straight leg's
    // middle).
    std::vector<Vec2> samples{from};
    const auto step = static_cast<std::size_t>(std::max(1, ctx.sample_interval));
    for (std::size_t i = step - 1; i < c.path.size(); i += step) samples.push_back(c.path[i]);
    if (!c.path.empty() && c.path.size() % step != 0) samples.push_back(c.path.back());
    json path = json::array();
    for (const Vec2& p : corners(samples)) path.push_back(point(p));
    json cj{{"action", c.action}, {"action_name", action_name(plan, c.action, agent)}, {"value", c.value}};
    if (!c.objectives.empty()) cj["objectives"] = c.objectives;
    cj["path"] = std::move(path);
    cands.push_back(std::move(cj));
    if (c.action == plan.best) {
      for (const auto& p : c.path) waypoints.push_back(point(p));
    }
  }
  json j{{"planned_at", planned_at},
         {"from", point(from)},
         {"best", plan.best},
         {"action_name", action_name(plan, plan.best, agent)},
         {"waypoints", std::move(waypoints)},
         {"candidates", std::move(cands)}};
  if (outlook) j["outlook"] = outlook_json(*outlook);
  return j;
}

void put_float(std::string& blob, double v) {
  const float f = static_cast<float>(v);
  char b[4];
  std::memcpy(b, &f, 4);
  blob.append(b, 4);
}

float get_float(const std::string& blob, std::size_t at) {
  float f;
  std::memcpy(&f, blob.data() + at, 4);
  return f;
}

}  // namespace

json tick_json(const TickContext& ctx, const EngineStep& step, const TeamScan& scans, const std::vector<TruthObject>* truth,
               std::optional<double> ospa2) {
  json det = json::array();
  for (const auto& s : scans.scans)
    for (const auto& z : s.detections_m) det.push_back(point(z));
  json est = json::array();
  for (const auto& e : step.estimates) est.push_back(estimate_json(e));
  json lmb = json::array();
  for (const auto& c : step.lmb.components) lmb.push_back(lmb_component_json(c));
  const AgentStep& lead = step.agents.front();
  const AgentModel& lead_model = ctx.agents.front();
  // The plan in force was made at the last replanning time: a multiple of the interval.
  json j{{"type", "tick"},
         {"t", step.t},
         {"agent", {{"x", lead.agent_m.x()}, {"y", lead.agent_m.y()}}},
         {"action", lead.action},
         {"action_name", action_name(lead.plan, lead.action, lead_model)},
         {"replanned", step.replanned},
         {"plan", json()},
         {"detections", std::move(det)},
         {"estimates", std::move(est)},
         {"lmb", std::move(lmb)},
         {"cardinality", step.cardinality},
         {"entropy", step.entropy},
         {"hypotheses", step.hypotheses},
         {"areas", areas_json(step.search)},
         {"mission", mission_summary_json(step.search)}};
  if (step.stop) j["stop"] = *step.stop;
  if (!lead.plan.candidates.empty())
    j["plan"] = plan_json(ctx, lead_model, lead.plan, step.planned_at, lead.planned_from, step.outlook);
  if (step.agents.size() > 1) {
    json team = json::array();
    std::size_t next_scan = 0;
    for (std::size_t i = 0; i < step.agents.size(); ++i) {
      const AgentStep& a = step.agents[i];
      const AgentModel& model = ctx.agents[i];
      json adet = json::array();
      if (next_scan < scans.scans.size() && scans.scans[next_scan].agent == static_cast<int>(i))
        for (const auto& z : scans.scans[next_scan++].detections_m) adet.push_back(point(z));
      json aj{{"name", model.params().name},
              {"agent", {{"x", a.agent_m.x()}, {"y", a.agent_m.y()}}},
              {"scanned", a.scanned},
              {"silent", a.silent},
              {"action", a.action},
              {"action_name", action_name(a.plan, a.action, model)},
              {"plan", json()},
              {"detections", std::move(adet)}};
      if (!a.plan.candidates.empty()) aj["plan"] = plan_json(ctx, model, a.plan, step.planned_at, a.planned_from, std::nullopt);
      team.push_back(std::move(aj));
    }
    j["agents"] = std::move(team);
    j["plan_rounds"] = step.plan_rounds;
  }
  if (truth) {
    json tj = json::array();
    for (const auto& o : *truth) tj.push_back({{"id", o.id}, {"x", o.pos().x()}, {"y", o.pos().y()}});
    j["truth"] = std::move(tj);
  }
  if (ospa2) j["ospa2"] = *ospa2;
  return j;
}

std::vector<ParticleSample> sample_particles(const Lmb& lmb, std::size_t max) {
  std::vector<ParticleSample> out;
  for (const auto& c : lmb.components) {
    // The SMC part of the label's mixture (the whole label when it has only that part).
    if (!(c.smc_weight > 0.0) || !c.cloud || c.cloud->size() == 0) continue;
    const ParticleCloud* cloud = c.cloud.get();
    ParticleSample s;
    s.label = c.label.str();
    s.r = c.r;
    const std::size_t n = cloud->size();
    // Normalised linear weights.
    std::vector<double> w(n);
    double top = cloud->log_w[0];
    for (double lw : cloud->log_w) top = std::max(top, lw);
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += w[i] = std::exp(cloud->log_w[i] - top);
    for (auto& x : w) x /= sum;
    if (n <= max) {
      for (std::size_t i = 0; i < n; ++i) {
        put_float(s.blob, cloud->px[i]);
        put_float(s.blob, cloud->py[i]);
        put_float(s.blob, w[i]);
      }
      s.count = static_cast<int>(n);
    } else if (max > 0) {
      double cum = w[0];
      std::size_t i = 0;
      for (std::size_t k = 0; k < max; ++k) {
        const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(max);
        while (cum < u && i + 1 < n) cum += w[++i];
        put_float(s.blob, cloud->px[i]);
        put_float(s.blob, cloud->py[i]);
        put_float(s.blob, 1.0 / static_cast<double>(max));
      }
      s.count = static_cast<int>(max);
    }
    out.push_back(std::move(s));
  }
  return out;
}

ParticleSample cut_sample(const ParticleSample& s, std::size_t max) {
  if (static_cast<std::size_t>(s.count) <= max) return s;
  ParticleSample out{s.label, s.r, 0, {}};
  if (max == 0) return out;
  const std::size_t n = static_cast<std::size_t>(s.count);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += get_float(s.blob, 12 * i + 8);
  double cum = get_float(s.blob, 8) / sum;
  std::size_t i = 0;
  for (std::size_t k = 0; k < max; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(max);
    while (cum < u && i + 1 < n) cum += get_float(s.blob, 12 * (++i) + 8) / sum;
    out.blob.append(s.blob, 12 * i, 8);
    put_float(out.blob, 1.0 / static_cast<double>(max));
  }
  out.count = static_cast<int>(max);
  return out;
}

std::vector<ParticleSample> cut_samples(const std::vector<ParticleSample>& s, std::size_t max) {
  std::vector<ParticleSample> out;
  out.reserve(s.size());
  for (const auto& x : s) out.push_back(cut_sample(x, max));
  return out;
}

json particles_json(int t, const std::vector<ParticleSample>& labels) {
  json lj = json::array();
  for (const auto& s : labels) {
    json pts = json::array();
    for (int i = 0; i < s.count; ++i) {
      const std::size_t at = 12 * static_cast<std::size_t>(i);
      pts.push_back(json::array({get_float(s.blob, at), get_float(s.blob, at + 4), get_float(s.blob, at + 8)}));
    }
    lj.push_back({{"label", s.label}, {"r", s.r}, {"points", std::move(pts)}});
  }
  return {{"type", "particles"}, {"t", t}, {"labels", std::move(lj)}};
}

json belief_view(const json& tick) {
  json b{{"t", tick.at("t")},
          {"cardinality", tick.at("cardinality")},
          {"entropy", tick.at("entropy")},
          {"hypotheses", tick.at("hypotheses")},
          {"lmb", tick.at("lmb")}};
  // Ticks stored before the search readout have none.
  if (tick.contains("areas")) b["areas"] = tick.at("areas");
  if (tick.contains("mission")) b["mission"] = tick.at("mission");
  return b;
}

namespace {

void thin_candidate_paths(json& node) {
  if (node.is_array()) {
    for (auto& v : node) thin_candidate_paths(v);
    return;
  }
  if (!node.is_object()) return;
  for (auto& [key, v] : node.items()) {
    if (key == "candidates" && v.is_array()) {
      for (auto& c : v) {
        if (!c.is_object() || !c.contains("path") || !c["path"].is_array()) continue;
        std::vector<Vec2> pts;
        bool points = true;
        for (const auto& p : c["path"]) {
          if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
            points = false;
            break;
          }
          pts.emplace_back(p[0].get<double>(), p[1].get<double>());
        }
        if (!points) continue;
        json path = json::array();
        for (const Vec2& p : corners(pts)) path.push_back(point(p));
        c["path"] = std::move(path);
      }
    } else {
      thin_candidate_paths(v);
    }
  }
}

}  // namespace

json tick_in_current_form(json tick) {
  thin_candidate_paths(tick);
  return tick;
}

json tracks_view(const json& tick) { return {{"t", tick.at("t")}, {"tracks", tick.at("estimates")}}; }

json plan_view(const json& tick) {
  json v{{"t", tick.at("t")},
         {"agent", tick.at("agent")},
         {"action", tick.at("action")},
         {"action_name", tick.at("action_name")},
         {"plan", tick.at("plan")}};
  if (tick.contains("agents")) v["agents"] = tick.at("agents");
  return v;
}

}  // namespace unisat::api
