#include "api/wire/mission_json.h"

#include <memory>
#include <utility>

#include "api/wire/json_reader.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;

// The engine (spatial_density.cpp) rejects mixtures nested deeper than this; the parser stops
// at the same depth so that hostile input cannot recurse further.
constexpr int kMaxMixtureDepth = 8;

// The readers (api/wire/json_reader.h) throw Bad; the public functions turn it into a ParamError.
using json_reader::at_index;
using json_reader::Bad;
using json_reader::boolean;
using json_reader::fail;
using json_reader::integer;
using json_reader::kind;
using json_reader::kUnbounded;
using json_reader::list;
using json_reader::num;
using json_reader::Object;
using json_reader::str;

Vec2 vec2(const json& v, const std::string& at) {
  if (!v.is_array() || v.size() != 2) fail(at, "must be an array of two numbers [x, y]");
  return {num(v[0], at_index(at, 0)), num(v[1], at_index(at, 1))};
}

Mat2 mat2(const json& v, const std::string& at) {
  if (!v.is_array() || v.size() != 2) fail(at, "must be a 2x2 matrix [[a, b], [c, d]]");
  Mat2 m;
  m.row(0) = vec2(v[0], at_index(at, 0)).transpose();
  m.row(1) = vec2(v[1], at_index(at, 1)).transpose();
  return m;
}

std::vector<double> nums(const json& v, const std::string& at) {
  return list(v, at, kUnbounded, num);
}

/// Enumerations: the wire names and their values.
template <class E>
using Names = std::initializer_list<std::pair<const char*, E>>;
const Names<MotionKind> kMotionNames = {
    {"random_walk", MotionKind::RandomWalk},
    {"near_constant_velocity", MotionKind::NearConstantVelocity}};
const Names<SmcEntropy> kSmcEntropyNames = {{"weights", SmcEntropy::Weights}, {"histogram", SmcEntropy::Histogram}};
const Names<AssociationMethod> kAssociationNames = {{"gibbs", AssociationMethod::Gibbs},
                                                    {"murty", AssociationMethod::Murty}};
const Names<BirthRule> kBirthRuleNames = {{"spread", BirthRule::Spread},
                                          {"per_measurement", BirthRule::PerMeasurement}};

template <class E>
auto choice(const Names<E>& names) {
  return [&names](const json& v, const std::string& at) {
    const std::string s = str(v, at);
    std::string reason = "must be one of";
    for (const auto& [n, e] : names) {
      if (s == n) return e;
      reason += std::string(reason.back() == 'f' ? " \"" : ", \"") + n + "\"";
    }
    fail(at, reason + " (got \"" + s + "\")");
  };
}

template <class E>
const char* name_of(const Names<E>& names, E e) {
  for (const auto& [n, v] : names)
    if (v == e) return n;
  return "?";
}

// ---- mission ----

SpatialDensity spatial(const json& j, const std::string& at, int depth);

auto spatial_at(int depth) {
  return [depth](const json& v, const std::string& at) { return spatial(v, at, depth); };
}

SpatialDensity spatial(const json& j, const std::string& at, int depth) {
  if (!j.is_object()) fail(at, "must be an object, not " + kind(j));
  if (!j.contains("type")) fail(at + "/type", "is required");
  const std::string type = str(j.at("type"), at + "/type");
  if (type == "gaussian") {
    Object o(j, at, {"type", "mean", "cov"});
    return GaussianSpatial{o.req("mean", vec2), o.req("cov", mat2)};
  }
  if (type == "uniform_polygon") {
    Object o(j, at, {"type", "vertices"});
    return UniformPolygonSpatial{o.req("vertices", [](const json& v, const std::string& p) {
      return list(v, p, kUnbounded, vec2);
    })};
  }
  if (type == "grid") {
    Object o(j, at, {"type", "origin", "cell", "weights"});
    GridSpatial g;
    o.opt("origin", g.origin_m, vec2);
    o.opt("cell", g.cell_m, num);
    g.weights = o.req("weights", [](const json& v, const std::string& p) {
      return list(v, p, kUnbounded, nums);
    });
    return g;
  }
  if (type == "mixture") {
    if (depth > kMaxMixtureDepth)
      fail(at, "mixtures nest deeper than " + std::to_string(kMaxMixtureDepth));
    Object o(j, at, {"type", "components"});
    auto m = std::make_shared<MixtureSpatial>();
    m->components = o.req("components", [depth](const json& v, const std::string& p) {
      return list(v, p, kUnbounded, [depth](const json& c, const std::string& cp) {
        Object co(c, cp, {"weight", "spatial"});
        MixtureComponent mc;
        co.opt("weight", mc.weight, num);
        mc.density = co.req("spatial", spatial_at(depth + 1));
        return mc;
      });
    });
    return m;
  }
  fail(at + "/type",
       "must be one of \"gaussian\", \"uniform_polygon\", \"grid\", \"mixture\" (got \"" + type +
           "\")");
}

Cluster cluster(const json& j, const std::string& at, std::size_t i) {
  Object o(j, at, {"name", "spatial", "cardinality"});
  Cluster c;
  c.name = "cluster" + std::to_string(i);
  o.opt("name", c.name, json_reader::name);
  c.spatial = o.req("spatial", spatial_at(0));
  c.cardinality = o.req("cardinality", [](const json& v, const std::string& p) {
    return list(v, p, kMaxClusterCardinality + 1, num);
  });
  return c;
}

std::vector<Cluster> read_clusters(const json& v, const std::string& at) {
  std::size_t i = 0;
  return list(v, at, kMaxClusters,
              [&i](const json& c, const std::string& cp) { return cluster(c, cp, i++); });
}

SensorParams sensor_params(const json& v, const std::string& p) {
  Object s(v, p, {"p_d", "r_in", "r_out", "sigma", "clutter_rate"});
  SensorParams r;
  s.opt("p_d", r.p_d, num);
  s.opt("r_in", r.r_in, num);
  s.opt("r_out", r.r_out, num);
  s.opt("sigma", r.sigma, num);
  s.opt("clutter_rate", r.clutter_rate, num);
  return r;
}

MotionParams read_motion(const json& v, const std::string& p, const MotionParams& base) {
  Object s(v, p, {"model", "sigma", "dt", "velocity_sigma"});
  MotionParams r = base;
  s.opt("model", r.model, choice(kMotionNames));
  s.opt("sigma", r.sigma, num);
  s.opt("dt", r.dt, num);
  s.opt("velocity_sigma", r.velocity_sigma, num);
  return r;
}

Mission read_mission(const json& j, const std::vector<std::string>& extra) {
  Mission m;
  const Object o(j, "",
                 {"name", "workspace", "clusters", "motion", "survival", "prior_survival", "sensor",
                  "birth", "agent", "agents", "filter", "duration", "stop"},
                 extra);
  o.opt("name", m.name, json_reader::name);
  m.workspace = o.req("workspace", [](const json& v, const std::string& p) {
    Object w(v, p, {"width", "height", "boundary"});
    Workspace ws;
    w.opt("width", ws.width_m, num);
    w.opt("height", ws.height_m, num);
    w.opt("boundary", ws.boundary_m, [](const json& b, const std::string& bp) {
      return list(b, bp, Workspace::kMaxBoundaryVertices, vec2);
    });
    return ws;
  });
  m.prior.clusters = o.req("clusters", read_clusters);
  o.opt("motion", m.motion, [](const json& v, const std::string& p) { return read_motion(v, p, MotionParams{}); });
  o.opt("survival", m.survival, num);
  // Expected objects last as found ones do unless the definition says otherwise (the world
  // and the model agree: one P_S for every object of the world).
  m.prior_survival = m.survival;
  o.opt("prior_survival", m.prior_survival, num);
  o.opt("sensor", m.sensor, sensor_params);
  o.opt("birth", m.birth, [](const json& v, const std::string& p) {
    Object s(v, p, {"enabled", "rule", "places", "learn_places", "r_b", "lambda_b", "sigma"});
    BirthParams r;
    s.opt("enabled", r.enabled, boolean);
    s.opt("rule", r.rule, choice(kBirthRuleNames));
    s.opt("places", r.places_m, [](const json& b, const std::string& bp) { return list(b, bp, BirthParams::kMaxPlaces, vec2); });
    s.opt("learn_places", r.learn_places, boolean);
    s.opt("r_b", r.r_b, num);
    s.opt("lambda_b", r.lambda_b, num);
    s.opt("sigma", r.sigma_m, num);
    return r;
  });
  // The team: "agent" (a team of one, as before teams) or "agents" (one or more), not both.
  const bool one_agent = o.find("agents") == nullptr;
  if (!one_agent && o.find("agent")) fail("/agent", "cannot be given with \"agents\" (a team of one is \"agent\" or a one-item \"agents\")");
  // The fields an aircraft of either form has.
  const auto flight = [](const Object& s, AgentParams& r) {
    s.opt("start", r.start_m, vec2);
    s.opt("speed", r.speed_mps, num);
    s.opt("headings", r.headings, integer);
  };
  if (one_agent) {
    o.opt("agent", m.agents.front(), [&](const json& v, const std::string& p) {
      Object s(v, p, {"start", "speed", "headings"});
      AgentParams r;
      flight(s, r);
      return r;
    });
  } else {
    m.agents = o.req("agents", [&](const json& v, const std::string& p) {
      std::size_t i = 0;
      auto team = list(v, p, static_cast<std::size_t>(Mission::kMaxAgents), [&](const json& a, const std::string& ap) {
        Object s(a, ap, {"name", "start", "speed", "headings", "sensor"});
        AgentParams r;
        r.name = "uav" + std::to_string(++i);
        s.opt("name", r.name, json_reader::name);
        flight(s, r);
        if (s.find("sensor")) r.sensor = s.req("sensor", sensor_params);
        return r;
      });
      if (team.empty()) fail(p, "must hold at least one agent");
      return team;
    });
  }
  o.opt("filter", m.filter, [](const json& v, const std::string& p) {
    Object s(v, p,
             {"particles", "max_hypotheses", "association", "prune_threshold", "gm_threshold",
              "resample_ess_ratio", "smc_entropy", "entropy_cell", "gate"});
    FilterParams r;
    s.opt("particles", r.particles, integer);
    s.opt("max_hypotheses", r.max_hypotheses, integer);
    s.opt("association", r.association, choice(kAssociationNames));
    s.opt("prune_threshold", r.prune_threshold, num);
    s.opt("gm_threshold", r.gm_threshold_m, num);
    s.opt("resample_ess_ratio", r.resample_ess_ratio, num);
    s.opt("smc_entropy", r.smc_entropy, choice(kSmcEntropyNames));
    s.opt("entropy_cell", r.entropy_cell_m, num);
    s.opt("gate", r.gate, num);
    return r;
  });
  o.opt("duration", m.duration_steps, integer);
  o.opt("stop", m.stop, [](const json& v, const std::string& p) {
    Object s(v, p, {"p_all_found", "expected_remaining"});
    StopRule r;
    if (s.find("p_all_found")) r.p_all_found = s.req("p_all_found", num);
    if (s.find("expected_remaining")) r.expected_remaining = s.req("expected_remaining", num);
    if (r.empty()) throw Bad{{p, "must hold p_all_found or expected_remaining (or both)"}};
    return r;
  });
  // Mission::validate() reports pointers with the JSON key names used above ("/agents/1/start",
  // "/filter/gm_threshold", "/birth/sigma", "/duration"); a team of one given as "agent" is
  // "/agent" in them.
  if (auto e = m.validate()) {
    if (one_agent && e->field.rfind("/agents/0", 0) == 0) e->field = "/agent" + e->field.substr(9);
    throw Bad{*e};
  }
  return m;
}

json vec2_json(const Vec2& v) { return json::array({v.x(), v.y()}); }

json spatial_json(const SpatialDensity& d) {
  return std::visit(
      [](const auto& x) -> json {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, GaussianSpatial>) {
          const Mat2& c = x.cov_m2;
          return {{"type", "gaussian"},
                  {"mean", vec2_json(x.mean_m)},
                  {"cov", json::array(
                              {json::array({c(0, 0), c(0, 1)}), json::array({c(1, 0), c(1, 1)})})}};
        } else if constexpr (std::is_same_v<T, UniformPolygonSpatial>) {
          json v = json::array();
          for (const auto& p : x.vertices_m) v.push_back(vec2_json(p));
          return {{"type", "uniform_polygon"}, {"vertices", std::move(v)}};
        } else if constexpr (std::is_same_v<T, GridSpatial>) {
          return {{"type", "grid"},
                  {"origin", vec2_json(x.origin_m)},
                  {"cell", x.cell_m},
                  {"weights", x.weights}};
        } else {
          json comps = json::array();
          if (x)
            for (const auto& c : x->components)
              comps.push_back({{"weight", c.weight}, {"spatial", spatial_json(c.density)}});
          return {{"type", "mixture"}, {"components", std::move(comps)}};
        }
      },
      d);
}

}  // namespace

std::variant<Mission, ParamError> mission_from_json(const json& j,
                                                    const std::vector<std::string>& extra_keys) {
  try {
    return read_mission(j, extra_keys);
  } catch (const Bad& b) {
    return b.error;
  }
}

std::variant<std::vector<Cluster>, ParamError> clusters_from_json(const json& j,
                                                                  const std::string& at) {
  try {
    return read_clusters(j, at);
  } catch (const Bad& b) {
    return b.error;
  }
}

std::variant<MotionParams, ParamError> motion_from_json(const json& j, const std::string& at,
                                                       const MotionParams& base) {
  try {
    return read_motion(j, at, base);
  } catch (const Bad& b) {
    return b.error;
  }
}

json motion_to_json(const MotionParams& mo) {
  return {{"model", name_of(kMotionNames, mo.model)},
          {"sigma", mo.sigma},
          {"dt", mo.dt},
          {"velocity_sigma", mo.velocity_sigma}};
}

json clusters_to_json(const std::vector<Cluster>& clusters) {
  json out = json::array();
  for (const auto& c : clusters)
    out.push_back(
        {{"name", c.name}, {"spatial", spatial_json(c.spatial)}, {"cardinality", c.cardinality}});
  return out;
}

json workspace_json(const Workspace& ws) {
  json j{{"width", ws.width_m}, {"height", ws.height_m}};
  if (ws.has_boundary()) {
    json b = json::array();
    for (const Vec2& p : ws.boundary_m) b.push_back(vec2_json(p));
    j["boundary"] = std::move(b);
  }
  return j;
}

json sensor_json(const SensorParams& s) {
  return {{"p_d", s.p_d}, {"r_in", s.r_in}, {"r_out", s.r_out}, {"sigma", s.sigma}, {"clutter_rate", s.clutter_rate}};
}

json mission_to_json(const Mission& m) {
  json clusters = clusters_to_json(m.prior.clusters);
  const auto& s = m.sensor;
  const auto& f = m.filter;
  json birth_places = json::array();
  for (const Vec2& p : m.birth.places_m) birth_places.push_back(vec2_json(p));
  json j{
      {"name", m.name},
      {"workspace", workspace_json(m.workspace)},
      {"clusters", std::move(clusters)},
      {"motion", motion_to_json(m.motion)},
      {"survival", m.survival},
      {"prior_survival", m.prior_survival},
      {"sensor", sensor_json(s)},
      {"birth",
       {{"enabled", m.birth.enabled},
        {"rule", name_of(kBirthRuleNames, m.birth.rule)},
        {"places", birth_places},
        {"learn_places", m.birth.learn_places},
        {"r_b", m.birth.r_b},
        {"lambda_b", m.birth.lambda_b},
        {"sigma", m.birth.sigma_m}}},
      {"filter",
       {{"particles", f.particles},
        {"max_hypotheses", f.max_hypotheses},
        {"association", name_of(kAssociationNames, f.association)},
        {"prune_threshold", f.prune_threshold},
        {"gm_threshold", f.gm_threshold_m},
        {"resample_ess_ratio", f.resample_ess_ratio},
        {"smc_entropy", name_of(kSmcEntropyNames, f.smc_entropy)},
        {"entropy_cell", f.entropy_cell_m},
        {"gate", f.gate}}},
      {"duration", m.duration_steps}};
  // A team of one with the default name and the mission's sensor stays "agent" (every
  // mission stored before teams reads and writes back the same).
  const auto agent_json = [](const AgentParams& a) {
    return json{{"start", vec2_json(a.start_m)}, {"speed", a.speed_mps}, {"headings", a.headings}};
  };
  const AgentParams& lead = m.agents.front();
  if (m.agents.size() == 1 && lead.name == AgentParams{}.name && !lead.sensor) {
    j["agent"] = agent_json(lead);
  } else {
    json team = json::array();
    for (const auto& a : m.agents) {
      json aj = agent_json(a);
      aj["name"] = a.name;
      if (a.sensor) aj["sensor"] = sensor_json(*a.sensor);
      team.push_back(std::move(aj));
    }
    j["agents"] = std::move(team);
  }
  if (!m.stop.empty()) {
    json stop = json::object();
    if (m.stop.p_all_found) stop["p_all_found"] = *m.stop.p_all_found;
    if (m.stop.expected_remaining) stop["expected_remaining"] = *m.stop.expected_remaining;
    j["stop"] = std::move(stop);
  }
  return j;
}

std::variant<Scan, ParamError> scan_from_json(const json& j) {
  try {
    const Object o(j, "", {"t", "agent", "detections"});
    Scan s;
    s.t = o.req("t", integer);
    s.agent_m = o.req("agent", [](const json& v, const std::string& p) {
      Object a(v, p, {"x", "y"});
      return Vec2{a.req("x", num), a.req("y", num)};  // braces: x is read first
    });
    o.opt("detections", s.detections_m,
          [](const json& v, const std::string& p) { return list(v, p, kUnbounded, vec2); });
    if (auto e = s.validate()) return *e;
    return s;
  } catch (const Bad& b) {
    return b.error;
  }
}

json scan_to_json(const Scan& s) {
  json det = json::array();
  for (const auto& z : s.detections_m) det.push_back(vec2_json(z));
  return {{"t", s.t},
          {"agent", {{"x", s.agent_m.x()}, {"y", s.agent_m.y()}}},
          {"detections", std::move(det)}};
}

namespace {

std::string team_names(const Mission& m) {
  std::string s;
  for (const auto& a : m.agents) s += (s.empty() ? "" : ", ") + a.name;
  return s;
}

}  // namespace

std::variant<TeamScan, ParamError> team_scan_from_json(const json& j, const Mission& m) {
  try {
    if (!j.is_object() || !j.contains("scans")) {
      // One agent's scan line: a team of one's.
      if (m.team_size() > 1 && j.is_object())
        return ParamError{"/scans", "is required: a team's scans name their agents ({\"t\", \"scans\": [{\"agent\", "
                                    "\"agent_pose\", \"detections\"}]})"};
      auto one = scan_from_json(j);
      if (auto* e = std::get_if<ParamError>(&one)) return *e;
      return TeamScan::of(std::get<Scan>(one));
    }
    const Object o(j, "", {"t", "scans", "poses", "link_lost"});
    TeamScan ts;
    ts.t = o.req("t", integer);
    const auto agent_named = [&](const json& v, const std::string& p) {
      const std::string name = json_reader::name(v, p);
      const int i = m.agent_index(name);
      if (i < 0) fail(p, "is no agent of the mission (its agents: " + team_names(m) + ")");
      return i;
    };
    o.opt("poses", ts.poses, [&](const json& v, const std::string& p) {
      return list(v, p, static_cast<std::size_t>(Mission::kMaxAgents), [&](const json& pj, const std::string& pp) {
        const Object po(pj, pp, {"agent", "agent_pose"});
        AgentPose a;
        a.agent = po.req("agent", agent_named);
        a.agent_m = po.req("agent_pose", [](const json& q, const std::string& qp) {
          Object qo(q, qp, {"x", "y"});
          return Vec2{qo.req("x", num), qo.req("y", num)};  // braces: x is read first
        });
        return a;
      });
    });
    o.opt("link_lost", ts.link_lost, [&](const json& v, const std::string& p) {
      return list(v, p, static_cast<std::size_t>(Mission::kMaxAgents), agent_named);
    });
    std::sort(ts.poses.begin(), ts.poses.end(), [](const AgentPose& a, const AgentPose& b) { return a.agent < b.agent; });
    std::sort(ts.link_lost.begin(), ts.link_lost.end());
    ts.scans = o.req("scans", [&](const json& v, const std::string& p) {
      return list(v, p, static_cast<std::size_t>(Mission::kMaxAgents), [&](const json& sj, const std::string& sp) {
        const Object so(sj, sp, {"agent", "agent_pose", "detections"});
        Scan s;
        s.t = ts.t;
        const std::string name = so.req("agent", json_reader::name);
        s.agent = m.agent_index(name);
        if (s.agent < 0) fail(so.ptr("agent"), "is no agent of the mission (its agents: " + team_names(m) + ")");
        s.agent_m = so.req("agent_pose", [](const json& a, const std::string& ap) {
          Object ao(a, ap, {"x", "y"});
          return Vec2{ao.req("x", num), ao.req("y", num)};  // braces: x is read first
        });
        so.opt("detections", s.detections_m,
               [](const json& d, const std::string& dp) { return list(d, dp, kUnbounded, vec2); });
        return s;
      });
    });
    // In the team's order; one scan per agent.
    std::vector<std::size_t> order(ts.scans.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return ts.scans[a].agent < ts.scans[b].agent; });
    for (std::size_t k = 1; k < order.size(); ++k)
      if (ts.scans[order[k]].agent == ts.scans[order[k - 1]].agent)
        return ParamError{"/scans/" + std::to_string(std::max(order[k], order[k - 1])) + "/agent",
                          "scans agent " + m.agents[static_cast<std::size_t>(ts.scans[order[k]].agent)].name +
                              " a second time in this tick"};
    std::vector<Scan> sorted;
    for (std::size_t i : order) sorted.push_back(ts.scans[i]);
    ts.scans = std::move(sorted);
    if (auto e = ts.validate(m.team_size())) {
      // Pointers into the sorted scans back to the posted ones.
      const std::string pre = "/scans/";
      if (e->field.rfind(pre, 0) == 0) {
        const std::size_t end = e->field.find('/', pre.size());
        const std::size_t k = std::stoul(e->field.substr(pre.size(), end - pre.size()));
        e->field = pre + std::to_string(order[k]) + (end == std::string::npos ? "" : e->field.substr(end));
      }
      return *e;
    }
    return ts;
  } catch (const Bad& b) {
    return b.error;
  }
}

json team_scan_to_json(const TeamScan& ts, const Mission& m) {
  if (m.team_size() == 1 && ts.scans.size() == 1) return scan_to_json(ts.scans.front());
  json scans = json::array();
  for (const auto& s : ts.scans) {
    json det = json::array();
    for (const auto& z : s.detections_m) det.push_back(vec2_json(z));
    scans.push_back({{"agent", m.agents[static_cast<std::size_t>(s.agent)].name},
                     {"agent_pose", {{"x", s.agent_m.x()}, {"y", s.agent_m.y()}}},
                     {"detections", std::move(det)}});
  }
  json out{{"t", ts.t}, {"scans", std::move(scans)}};
  if (!ts.poses.empty()) {
    json poses = json::array();
    for (const auto& p : ts.poses)
      poses.push_back({{"agent", m.agents[static_cast<std::size_t>(p.agent)].name},
                       {"agent_pose", {{"x", p.agent_m.x()}, {"y", p.agent_m.y()}}}});
    out["poses"] = std::move(poses);
  }
  if (!ts.link_lost.empty()) {
    json lost = json::array();
    for (int i : ts.link_lost) lost.push_back(m.agents[static_cast<std::size_t>(i)].name);
    out["link_lost"] = std::move(lost);
  }
  return out;
}

}  // namespace unisat::api
