#include "api/wire/mission_bundle.h"

#include <climits>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "api/routes/mission_service.h"
#include "api/wire/base64.h"
#include "api/wire/json_reader.h"
#include "api/wire/mission_json.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;
using json_reader::at_index;
using json_reader::at_key;
using json_reader::Bad;
using json_reader::fail;
using json_reader::Object;

constexpr std::uint64_t kMaxExact = 1ull << 53;  // integers beyond are not exact in a JSON double

/// `j` as compact JSON text. Invalid UTF-8 (only possible in a tree built in code, the parser
/// rejects it) is replaced rather than thrown on.
std::string text_of(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

/// A JSON string literal of `s`.
std::string quoted(const std::string& s) { return text_of(json(s)); }

// ---- readers (throw Bad, as api/wire/json_reader.h) ----

/// An integer that fits in 64 bits (integral floats within 2^53 too, as the other readers).
std::int64_t int64(const json& v, const std::string& at) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(INT64_MAX)) return static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    return v.get<std::int64_t>();
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) <= static_cast<double>(kMaxExact))
      return static_cast<std::int64_t>(d);
  }
  fail(at, v.is_number() ? "must be an integer (milliseconds), not " + v.dump()
                         : "must be an integer (milliseconds), not " + json_reader::kind(v));
}

std::uint64_t seed(const json& v, const std::string& at) {
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() <= kMaxExact) return v.get<std::uint64_t>();
  } else if (v.is_number_integer()) {
    if (v.get<std::int64_t>() >= 0) return static_cast<std::uint64_t>(v.get<std::int64_t>());
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (d >= 0 && d <= static_cast<double>(kMaxExact) && d == std::floor(d))
      return static_cast<std::uint64_t>(d);
  }
  fail(at, "must be an integer in 0..9007199254740992");
}

int tick_t(const json& v, const std::string& at) {
  return json_reader::integer_in(v, at, 0, INT_MAX);
}

/// Member `key` of the object `obj` at `at`, which is required. Unlike json_reader::Object it
/// lets other keys be: a tick message has many fields the bundle does not read.
const json& member(const json& obj, const std::string& at, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(at_key(at, key), "is required");
  return *it;
}

void require_object(const json& v, const std::string& at, const char* what) {
  if (!v.is_object())
    fail(at, std::string("must be an object (") + what + "), not " + json_reader::kind(v));
}

BundleMission read_mission(const json& v, const std::string& at) {
  const Object o = Object::exactly(v, at,
                                   {"name", "state", "source", "planner", "seed", "scenario",
                                    "speed", "created_ms", "updated_ms", "error"});
  BundleMission m;
  m.name = o.req("name", json_reader::str);
  m.state = o.req("state", json_reader::str);
  bool known = false;
  std::string states;
  for (const char* s : kMissionStates) {
    known = known || m.state == s;
    states += (states.empty() ? "" : ", ") + std::string(s);
  }
  if (!known) fail(o.ptr("state"), "must be a mission state: one of " + states);
  m.source = o.req("source", json_reader::str);
  m.planner = o.req("planner", json_reader::str);
  m.seed = o.req("seed", seed);
  if (const json& s = o.field("scenario"); !s.is_null()) {
    if (!s.is_string())
      fail(o.ptr("scenario"),
           "must be a built-in scenario's name or null, not " + json_reader::kind(s));
    m.scenario = s.get<std::string>();
  }
  m.speed = o.req("speed", json_reader::num);
  if (m.speed < 0 || m.speed > kMaxSpeed)
    fail(o.ptr("speed"), "must be in 0..1000 (ticks per second, 0 = as fast as possible)");
  m.created_ms = o.req("created_ms", int64);
  m.updated_ms = o.req("updated_ms", int64);
  m.error = o.req("error", json_reader::str);
  return m;
}

/// The mission's copies of the definition's fields must agree with it.
void check_agreement(const BundleMission& m, const MissionRequest& r) {
  auto mismatch = [](const char* field, const std::string& got, const std::string& def) {
    fail(std::string("/mission/") + field,
         got + " does not match the definition's " + field + " " + def);
  };
  auto q = [](const std::string& s) { return "'" + s + "'"; };
  if (m.source != source_name(r.source)) mismatch("source", q(m.source), q(source_name(r.source)));
  if (m.planner != r.planner) mismatch("planner", q(m.planner), q(r.planner));
  if (m.seed != r.seed) mismatch("seed", std::to_string(m.seed), std::to_string(r.seed));
  // The scenario column is the definition's built-in name (or "": none).
  if (m.scenario != r.scenario_name)
    mismatch("scenario", m.scenario.empty() ? "null" : q(m.scenario),
             r.scenario_name.empty() ? "(none)" : q(r.scenario_name));
}

/// Fails unless `t` (at `at`) is after `prev` (-1: the first) and before the mission's end.
void check_t(int t, int prev, int duration, const std::string& at, const char* what) {
  if (prev >= 0 && t <= prev)
    fail(at, std::to_string(t) + " is not after the previous " + what + "'s " +
                 std::to_string(prev) + ": " + what + "s are out of order");
  if (t >= duration)
    fail(at, std::to_string(t) + " is beyond the mission: its duration is " +
                 std::to_string(duration) + " ticks (t 0.." + std::to_string(duration - 1) + ")");
}

std::vector<BundleScan> read_scans(const json& v, const Mission& mission) {
  const int duration = mission.duration_steps;
  const json& scans = json_reader::array(v, "/scans");
  std::vector<BundleScan> out;
  out.reserve(scans.size());
  int prev = -1;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const std::string at = at_index("/scans", i);
    auto parsed = team_scan_from_json(scans[i], mission);
    if (const auto* e = std::get_if<ParamError>(&parsed)) throw Bad{e->prefixed(at)};
    const TeamScan& s = std::get<TeamScan>(parsed);
    check_t(s.t, prev, duration, at + "/t", "scan");
    prev = s.t;
    out.push_back(BundleScan{s.t, text_of(team_scan_to_json(s, mission))});
  }
  return out;
}

// The server reads a stored tick message back (the mission's views when it is loaded, the
// particle frames, tracks.csv, the GeoJSON and CoT exports), so an imported message must have
// the shape of api/wire/tick_json.h wherever those readers look. A double of the engine may be null
// (nlohmann writes a NaN as null), as the readers allow, except an LMB component's r.

/// A number, or null.
void number_or_null(const json& v, const std::string& at) {
  if (!v.is_number() && !v.is_null())
    fail(at, "must be a number or null, not " + json_reader::kind(v));
}

/// [x, y]: two numbers (or nulls).
void point(const json& v, const std::string& at) {
  if (!v.is_array() || v.size() != 2)
    fail(at, "must be a point [x, y], not " + json_reader::kind(v));
  number_or_null(v[0], at_index(at, 0));
  number_or_null(v[1], at_index(at, 1));
}

/// An array of points.
void points(const json& v, const std::string& at) {
  json_reader::array(v, at);
  for (std::size_t i = 0; i < v.size(); ++i) point(v[i], at_index(at, i));
}

/// The labels of an array of {"label", "kind", "r", "mean", "cov"} objects at `at`
/// (api/wire/belief_json.h: "estimates", "lmb"); `r_number`: r must be a number (the particle frames
/// read it as one).
std::vector<std::string> labels_of(const json& v, const std::string& at, bool r_number) {
  const json& a = json_reader::array(v, at);
  std::vector<std::string> out;
  out.reserve(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::string ak = at_index(at, k);
    require_object(a[k], ak, "with a \"label\", \"kind\", \"r\", \"mean\" and \"cov\"");
    out.push_back(json_reader::str(member(a[k], ak, "label"), at_key(ak, "label")));
    json_reader::str(member(a[k], ak, "kind"), at_key(ak, "kind"));
    if (r_number)
      json_reader::num(member(a[k], ak, "r"), at_key(ak, "r"));
    else
      number_or_null(member(a[k], ak, "r"), at_key(ak, "r"));
    point(member(a[k], ak, "mean"), at_key(ak, "mean"));
    const std::string cov_at = at_key(ak, "cov");
    const json& cov = member(a[k], ak, "cov");
    if (!cov.is_array() || cov.size() != 2)
      fail(cov_at, "must be a 2x2 matrix [[a, b], [c, d]], not " + json_reader::kind(cov));
    point(cov[0], at_index(cov_at, 0));
    point(cov[1], at_index(cov_at, 1));
  }
  return out;
}

/// The plan of a tick message at `at`: null, or {"planned_at", "from", "best", "action_name",
/// "waypoints", "candidates": [{"action", "action_name", "value", "path"}]}.
void read_plan(const json& plan, const std::string& at) {
  if (plan.is_null()) return;
  require_object(plan, at, "the plan in force, or null");
  json_reader::integer(member(plan, at, "planned_at"), at_key(at, "planned_at"));
  point(member(plan, at, "from"), at_key(at, "from"));
  json_reader::integer(member(plan, at, "best"), at_key(at, "best"));
  json_reader::str(member(plan, at, "action_name"), at_key(at, "action_name"));
  points(member(plan, at, "waypoints"), at_key(at, "waypoints"));
  const std::string cat = at_key(at, "candidates");
  const json& candidates = json_reader::array(member(plan, at, "candidates"), cat);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::string ci = at_index(cat, i);
    require_object(candidates[i], ci, "a candidate trajectory");
    json_reader::integer(member(candidates[i], ci, "action"), at_key(ci, "action"));
    json_reader::str(member(candidates[i], ci, "action_name"), at_key(ci, "action_name"));
    number_or_null(member(candidates[i], ci, "value"), at_key(ci, "value"));
    points(member(candidates[i], ci, "path"), at_key(ci, "path"));
  }
}

constexpr const char* kNotInBelief = " is not a label of this tick's belief";

/// The tick message at `at`, checked to belong to tick `t`, into the columns of `bt`; the
/// labels of its belief ("lmb").
std::set<std::string> read_message(const json& m, const std::string& at, BundleTick& bt) {
  require_object(m, at, "a tick message");
  if (const json& type = member(m, at, "type");
      !type.is_string() || type.get_ref<const std::string&>() != "tick")
    fail(at_key(at, "type"), "must be \"tick\"");
  if (const int t = json_reader::integer(member(m, at, "t"), at_key(at, "t")); t != bt.t)
    fail(at_key(at, "t"),
         std::to_string(t) + " does not match the entry's t " + std::to_string(bt.t));
  const std::string agent_at = at_key(at, "agent");
  const json& agent = member(m, at, "agent");
  require_object(agent, agent_at, "{\"x\", \"y\"}");
  bt.agent_x = json_reader::num(member(agent, agent_at, "x"), at_key(agent_at, "x"));
  bt.agent_y = json_reader::num(member(agent, agent_at, "y"), at_key(agent_at, "y"));
  bt.action = json_reader::integer(member(m, at, "action"), at_key(at, "action"));
  json_reader::str(member(m, at, "action_name"), at_key(at, "action_name"));
  read_plan(member(m, at, "plan"), at_key(at, "plan"));
  // A team's tick: its aircraft, each {"name", "agent": {"x", "y"}, "action_name", "plan"} at
  // least (api/wire/tick_team.h reads them for the GeoJSON, CoT and plan exports).
  if (const auto team = m.find("agents"); team != m.end()) {
    const std::string tat = at_key(at, "agents");
    const json& agents = json_reader::array(*team, tat);
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const std::string ai = at_index(tat, i);
      require_object(agents[i], ai, "an aircraft of the team");
      json_reader::str(member(agents[i], ai, "name"), at_key(ai, "name"));
      const std::string pat = at_key(ai, "agent");
      const json& pose = member(agents[i], ai, "agent");
      require_object(pose, pat, "{\"x\", \"y\"}");
      number_or_null(member(pose, pat, "x"), at_key(pat, "x"));
      number_or_null(member(pose, pat, "y"), at_key(pat, "y"));
      json_reader::str(member(agents[i], ai, "action_name"), at_key(ai, "action_name"));
      read_plan(member(agents[i], ai, "plan"), at_key(ai, "plan"));
    }
  }
  bt.entropy = json_reader::num(member(m, at, "entropy"), at_key(at, "entropy"));
  if (const auto it = m.find("ospa2"); it != m.end())
    bt.ospa2 = json_reader::num(*it, at_key(at, "ospa2"));
  const std::string card_at = at_key(at, "cardinality");
  const json& cardinality = json_reader::array(member(m, at, "cardinality"), card_at);
  for (std::size_t n = 0; n < cardinality.size(); ++n)
    number_or_null(cardinality[n], at_index(card_at, n));
  json_reader::integer_in(member(m, at, "hypotheses"), at_key(at, "hypotheses"), 0, INT_MAX);
  const std::string est_at = at_key(at, "estimates");
  const auto estimates = labels_of(member(m, at, "estimates"), est_at, false);
  const auto lmb = labels_of(member(m, at, "lmb"), at_key(at, "lmb"), true);
  std::set<std::string> belief(lmb.begin(), lmb.end());
  for (std::size_t k = 0; k < estimates.size(); ++k)
    if (!belief.count(estimates[k]))
      fail(at_key(at_index(est_at, k), "label"), "'" + estimates[k] + "'" + kNotInBelief);
  bt.estimates = static_cast<int>(estimates.size());
  return belief;
}

BundleParticles read_particles(const json& v, const std::string& at,
                               const std::set<std::string>& belief, bool float_clouds) {
  const Object o = Object::exactly(v, at, {"label", "count", "data"});
  BundleParticles p;
  p.label = o.req("label", json_reader::str);
  if (!belief.count(p.label)) fail(o.ptr("label"), "'" + p.label + "'" + kNotInBelief);
  p.count = o.req("count", [](const json& c, const std::string& pc) {
    return json_reader::integer_in(c, pc, 0, kMaxBundleParticles);
  });
  auto blob = base64_decode(o.req("data", json_reader::str));
  if (!blob) fail(o.ptr("data"), "is not valid base64 (RFC 4648, standard alphabet, padded)");
  const auto n = static_cast<std::size_t>(p.count);
  // The sizes of db/cloud_blob.h (api/ does not include db/).
  const std::size_t want = float_clouds ? 12 * n : 20 + 6 * n;
  if (blob->size() != want)
    fail(o.ptr("data"), "decodes to " + std::to_string(blob->size()) + " bytes, not the " + std::to_string(want) +
                            " of " + std::to_string(p.count) +
                            (float_clouds ? " particles (12 bytes each: float32 x, y, w)"
                                          : " particles (a 20-byte box, then 6 bytes each: uint16 x, y, w)"));
  p.blob = std::move(*blob);
  return p;
}

/// `drawable`: the labels with a cloud stored so far (version 3), which `clouds` may list.
BundleTick read_tick(const json& v, const std::string& at, int prev, int duration, bool float_clouds,
                     std::set<std::string>& drawable) {
  const Object o = float_clouds ? Object(v, at, {"t", "at_ms", "particles", "tick"})
                                : Object(v, at, {"t", "at_ms", "clouds", "particles", "tick"});
  BundleTick bt;
  bt.t = o.req("t", tick_t);
  check_t(bt.t, prev, duration, o.ptr("t"), "tick");
  bt.at_ms = o.req("at_ms", int64);
  const json& message = o.field("tick");
  const auto belief = read_message(message, o.ptr("tick"), bt);
  if (const json* ps = o.find("particles")) {
    const std::string pat = o.ptr("particles");
    json_reader::array(*ps, pat);
    std::set<std::string> seen;
    for (std::size_t k = 0; k < ps->size(); ++k) {
      const std::string ak = at_index(pat, k);
      bt.particles.push_back(read_particles((*ps)[k], ak, belief, float_clouds));
      if (!seen.insert(bt.particles.back().label).second)
        fail(at_key(ak, "label"),
             "'" + bt.particles.back().label + "' has particles twice in this tick");
      drawable.insert(bt.particles.back().label);
    }
  }
  if (const json* cs = o.find("clouds")) {
    const std::string cat = o.ptr("clouds");
    json_reader::array(*cs, cat);
    std::set<std::string> seen;
    for (std::size_t k = 0; k < cs->size(); ++k) {
      const std::string ak = at_index(cat, k);
      const std::string label = json_reader::str((*cs)[k], ak);
      if (!belief.count(label)) fail(ak, "'" + label + "'" + kNotInBelief);
      if (!seen.insert(label).second) fail(ak, "'" + label + "' is listed twice");
      if (!drawable.count(label)) fail(ak, "'" + label + "' has no cloud in this tick's particles or an earlier tick's");
      bt.clouds.push_back(label);
    }
  }
  bt.json = text_of(message);
  return bt;
}

std::vector<BundleTick> read_ticks(const json& v, int duration, bool float_clouds) {
  const json& ticks = json_reader::array(v, "/ticks");
  std::vector<BundleTick> out;
  out.reserve(ticks.size());
  std::set<std::string> drawable;
  for (std::size_t i = 0; i < ticks.size(); ++i)
    out.push_back(read_tick(ticks[i], at_index("/ticks", i), out.empty() ? -1 : out.back().t, duration, float_clouds,
                            drawable));
  return out;
}

/// Both lists are in increasing t: walks them together and fails at the first t only one has.
void check_pairs(const std::vector<BundleScan>& scans, const std::vector<BundleTick>& ticks) {
  std::size_t i = 0, k = 0;
  while (i < scans.size() || k < ticks.size()) {
    if (k == ticks.size() || (i < scans.size() && scans[i].t < ticks[k].t))
      fail(at_index("/scans", i), "no tick with t=" + std::to_string(scans[i].t));
    if (i == scans.size() || ticks[k].t < scans[i].t)
      fail(at_index("/ticks", k), "no scan with t=" + std::to_string(ticks[k].t));
    ++i;
    ++k;
  }
}

std::vector<BundleEvent> read_events(const json& v, int last_tick) {
  const json& events = json_reader::array(v, "/events");
  std::vector<BundleEvent> out;
  out.reserve(events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Object o =
        Object::exactly(events[i], at_index("/events", i), {"t", "at_ms", "kind", "event"});
    BundleEvent e;
    e.t = o.req("t", [](const json& t, const std::string& at) {
      return json_reader::integer_in(t, at, -1, INT_MAX);
    });
    if (e.t > last_tick)
      fail(o.ptr("t"),
           std::to_string(e.t) +
               (last_tick < 0 ? " is beyond the last tick: the bundle has no ticks"
                              : " is beyond the last tick's t " + std::to_string(last_tick)));
    e.at_ms = o.req("at_ms", int64);
    e.kind = o.req("kind", json_reader::str);
    if (e.kind.empty()) fail(o.ptr("kind"), "must not be empty");
    const json& event = o.field("event");
    require_object(event, o.ptr("event"), "the event");
    e.json = text_of(event);
    out.push_back(std::move(e));
  }
  return out;
}

MissionBundle read_bundle(const json& j) {
  if (!j.is_object()) fail("", "must be an object (a mission bundle), not " + json_reader::kind(j));
  // Format and version first: a bundle of another version may have other fields.
  const auto format = j.find("format");
  if (format == j.end())
    fail("/format",
         std::string("is required: a mission bundle has \"format\": \"") + kBundleFormat + "\"");
  if (!format->is_string() || format->get_ref<const std::string&>() != kBundleFormat)
    fail("/format", std::string("must be \"") + kBundleFormat + "\": this is not a mission bundle");
  const auto version_it = j.find("version");
  if (version_it == j.end()) fail("/version", "is required");
  const int version = json_reader::integer(*version_it, "/version");
  if (version < 1 || version > kBundleVersion)
    fail("/version", "version " + std::to_string(version) +
                         " is not supported: this server reads versions 1 to " +
                         std::to_string(kBundleVersion));
  const Object o = Object::exactly(
      j, "", {"format", "version", "mission", "definition", "scans", "ticks", "events"});
  MissionBundle b;
  b.mission = read_mission(o.field("mission"), "/mission");
  json definition = o.field("definition");
  if (version == 1) {
    // Version 1 is from before the goal-directed planner took the name "unisat": its "unisat"
    // is the paper's planner, "unisat-paper" now (as the database's migration 2 renames it).
    if (b.mission.planner == "unisat") b.mission.planner = "unisat-paper";
    if (definition.is_object())
      if (auto p = definition.find("planner"); p != definition.end() && *p == "unisat") *p = "unisat-paper";
  }
  auto request = mission_request_from_json(definition);
  if (const auto* e = std::get_if<ParamError>(&request)) throw Bad{e->prefixed("/definition")};
  b.request = std::get<MissionRequest>(std::move(request));
  b.definition_json = text_of(mission_request_to_json(b.request));
  check_agreement(b.mission, b.request);
  const int duration = b.request.scenario.mission.duration_steps;
  b.scans = read_scans(o.field("scans"), b.request.scenario.mission);
  b.float_clouds = version < 3;
  b.ticks = read_ticks(o.field("ticks"), duration, b.float_clouds);
  check_pairs(b.scans, b.ticks);
  b.events = read_events(o.field("events"), b.ticks.empty() ? -1 : b.ticks.back().t);
  return b;
}

}  // namespace

// ---- BundleWriter ----

BundleWriter::BundleWriter(const BundleMission& m, const std::string& definition_json) {
  const json mission{{"name", m.name},
                     {"state", m.state},
                     {"source", m.source},
                     {"planner", m.planner},
                     {"seed", m.seed},
                     {"scenario", m.scenario.empty() ? json() : json(m.scenario)},
                     {"speed", m.speed},
                     {"created_ms", m.created_ms},
                     {"updated_ms", m.updated_ms},
                     {"error", m.error}};
  out_ = "{\"format\":";
  out_ += quoted(kBundleFormat);
  out_ += ",\"version\":";
  out_ += std::to_string(kBundleVersion);
  out_ += ",\n\"mission\":";
  out_ += text_of(mission);
  out_ += ",\n\"definition\":";
  out_ += definition_json;
  out_ += ",\n\"scans\":[";
}

void BundleWriter::enter(Section s) {
  if (s < section_)
    throw std::logic_error("BundleWriter: add all scans, then all ticks, then all events");
  while (section_ < s) {
    out_ += section_ == Section::Scans ? "],\n\"ticks\":[" : "],\n\"events\":[";
    section_ = section_ == Section::Scans ? Section::Ticks : Section::Events;
    first_ = true;
  }
  out_ += first_ ? "\n" : ",\n";  // one entry per line
  first_ = false;
}

void BundleWriter::add_scan(const BundleScan& scan) {
  enter(Section::Scans);
  out_ += scan.json;
}

void BundleWriter::add_tick(const BundleTick& tick) {
  enter(Section::Ticks);
  out_ += "{\"t\":";
  out_ += std::to_string(tick.t);
  out_ += ",\"at_ms\":";
  out_ += std::to_string(tick.at_ms);
  out_ += ",\"clouds\":[";
  for (std::size_t k = 0; k < tick.clouds.size(); ++k) {
    if (k > 0) out_ += ',';
    out_ += quoted(tick.clouds[k]);
  }
  out_ += "],\"particles\":[";
  for (std::size_t k = 0; k < tick.particles.size(); ++k) {
    const BundleParticles& p = tick.particles[k];
    out_ += k == 0 ? "{\"label\":" : ",{\"label\":";
    out_ += quoted(p.label);
    out_ += ",\"count\":";
    out_ += std::to_string(p.count);
    out_ += ",\"data\":\"";
    out_ += base64_encode(p.blob);
    out_ += "\"}";
  }
  out_ += "],\"tick\":";
  out_ += tick.json;
  out_ += '}';
}

void BundleWriter::add_event(const BundleEvent& event) {
  enter(Section::Events);
  out_ += "{\"t\":";
  out_ += std::to_string(event.t);
  out_ += ",\"at_ms\":";
  out_ += std::to_string(event.at_ms);
  out_ += ",\"kind\":";
  out_ += quoted(event.kind);
  out_ += ",\"event\":";
  out_ += event.json;
  out_ += '}';
}

std::string BundleWriter::finish() && {
  // Close the open section and any after it that got nothing.
  while (section_ < Section::Events) {
    out_ += section_ == Section::Scans ? "],\n\"ticks\":[" : "],\n\"events\":[";
    section_ = section_ == Section::Scans ? Section::Ticks : Section::Events;
  }
  out_ += "]}\n";
  return std::move(out_);
}

// ---- parse_bundle ----

std::variant<MissionBundle, ParamError> parse_bundle(const json& j) {
  try {
    return read_bundle(j);
  } catch (const Bad& b) {
    return b.error;
  } catch (const json::exception& e) {  // not expected: the readers check types before reading
    return ParamError{"", std::string("is not a valid mission bundle: ") + e.what()};
  }
}

}  // namespace unisat::api
