#include "api/wire/autopilot_json.h"

#include <cmath>
#include <regex>

#include "api/wire/json_reader.h"

namespace unisat::api {

using json = nlohmann::json;
using namespace json_reader;

namespace {

constexpr int kSerialBauds[] = {9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1500000};
constexpr double kMaxAltM = 10000.0;
constexpr double kMaxPoseDistanceM = 100000.0;  // as the geodetic imports: within 100 km of the origin

int agent_named(const json& v, const std::string& at, const Mission& m) {
  const std::string n = name(v, at);
  const int i = m.agent_index(n);
  if (i < 0) {
    std::string names;
    for (const auto& a : m.agents) names += (names.empty() ? "" : ", ") + a.name;
    fail(at, "is no agent of the mission (its agents: " + names + ")");
  }
  return i;
}

/// "agent" of a body, or the team of one's aircraft when absent.
int agent_of(const Object& o, const Mission& m) {
  if (const json* v = o.find("agent")) return agent_named(*v, o.ptr("agent"), m);
  if (m.team_size() > 1) fail(o.ptr("agent"), "is required: the mission flies a team");
  return 0;
}

double alt_of(const json& v, const std::string& at) {
  const double a = num(v, at);
  if (!(a > 0.0 && a <= kMaxAltM)) fail(at, "must be in (0, 10000] metres above home");
  return a;
}

std::string link_of(const json& v, const std::string& at) {
  const std::string s = str(v, at);
  if (auto e = link_url_error(s)) fail(at, *e);
  return s;
}

std::string short_text(const json& v, const std::string& at, std::size_t max = 300) {
  const std::string s = str(v, at);
  if (s.size() > max) fail(at, "is longer than " + std::to_string(max) + " bytes");
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) fail(at, "holds a control character");
  return s;
}

std::string one_of(const json& v, const std::string& at, std::initializer_list<const char*> allowed) {
  const std::string s = str(v, at);
  std::string list;
  for (const char* a : allowed) {
    if (s == a) return s;
    list += (list.empty() ? "\"" : ", \"") + std::string(a) + "\"";
  }
  fail(at, "must be one of " + list);
}

}  // namespace

std::optional<std::string> link_url_error(const std::string& url) {
  static const std::regex serial(R"(^serial://(/dev/[A-Za-z0-9._/-]+):(\d{1,7})$)");
  static const std::regex net(R"(^(udpin|udpout|tcpin|tcpout|tcp)://(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.-]+):(\d{1,5})$)");
  const std::string forms =
      "a link is udpin://HOST:PORT, udpout://HOST:PORT, tcpout://HOST:PORT, tcpin://HOST:PORT or "
      "serial:///dev/NAME:BAUD";
  if (url.size() > 300) return "is longer than 300 bytes: " + forms;
  std::smatch m;
  if (std::regex_match(url, m, serial)) {
    const int baud = std::stoi(m[2].str());
    for (int b : kSerialBauds)
      if (b == baud) return std::nullopt;
    return "baud " + m[2].str() + " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1500000";
  }
  if (!std::regex_match(url, m, net)) return "'" + url + "': " + forms;
  const int port = std::stoi(m[3].str());
  const bool listens = m[1] == "udpin" || m[1] == "tcpin";
  if (port > 65535 || (port < 1 && !listens))
    return "port " + m[3].str() + " is not in " + (listens ? "0" : "1") + "..65535" + (listens ? " (0: any free port)" : "");
  return std::nullopt;
}

std::variant<std::vector<AutopilotConfig>, ParamError> autopilots_from_json(const json& j, const Mission& m,
                                                                            const std::string& at) {
  try {
    auto out = list(j, at, static_cast<std::size_t>(Mission::kMaxAgents), [&](const json& v, const std::string& p) {
      const Object o(v, p, {"agent", "link", "alt"});
      AutopilotConfig c;
      c.agent = agent_of(o, m);
      c.link = o.req("link", link_of);
      if (const json* a = o.find("alt")) c.alt_m = alt_of(*a, o.ptr("alt"));
      return c;
    });
    for (std::size_t i = 0; i < out.size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if (out[i].agent == out[k].agent)
          fail(at_index(at, i) + "/agent", "names " + m.agents[static_cast<std::size_t>(out[i].agent)].name +
                                               " a second time (one link per aircraft)");
    return out;
  } catch (const Bad& b) {
    return b.error;
  }
}

json autopilots_to_json(const std::vector<AutopilotConfig>& a, const Mission& m) {
  json out = json::array();
  for (const auto& c : a) {
    json e{{"agent", m.agents[static_cast<std::size_t>(c.agent)].name}, {"link", c.link}};
    if (c.alt_m) e["alt"] = *c.alt_m;
    out.push_back(std::move(e));
  }
  return out;
}

std::variant<AutopilotChange, ParamError> autopilot_change_from_json(const json& j) {
  try {
    const Object o(j, "", {"link", "alt", "follow"});
    AutopilotChange c;
    if (const json* v = o.find("link"))
      c.link = v->is_null() ? std::optional<std::string>() : std::optional<std::string>(link_of(*v, o.ptr("link")));
    if (const json* v = o.find("alt"))
      c.alt_m = v->is_null() ? std::optional<double>() : std::optional<double>(alt_of(*v, o.ptr("alt")));
    o.opt("follow", c.follow, boolean);
    if (!c.link && !c.alt_m && !c.follow) fail("", "must change at least one of link, alt and follow");
    return c;
  } catch (const Bad& b) {
    return b.error;
  }
}

std::variant<json, ParamError> autopilot_report_from_json(const json& j) {
  try {
    const Object o(j, "", {"link", "listening", "error", "vehicle", "upload"});
    json r{{"link", o.req("link", [](const json& v, const std::string& p) { return one_of(v, p, {"waiting", "up", "lost"}); })}};
    if (const json* v = o.find("listening")) r["listening"] = link_of(*v, o.ptr("listening"));
    if (const json* v = o.find("error")) r["error"] = short_text(*v, o.ptr("error"));
    if (const json* v = o.find("vehicle")) {
      const Object vo(*v, o.ptr("vehicle"), {"system", "component", "autopilot", "type", "mode", "mission_mode", "armed"});
      const auto byte = [](const json& x, const std::string& p) { return integer_in(x, p, 0, 255); };
      r["vehicle"] = {{"system", vo.req("system", byte)},
                      {"component", vo.req("component", byte)},
                      {"autopilot", vo.req("autopilot", [](const json& x, const std::string& p) { return short_text(x, p, 40); })},
                      {"type", vo.req("type", byte)},
                      {"mode", vo.req("mode", [](const json& x, const std::string& p) { return short_text(x, p, 40); })},
                      {"mission_mode", vo.req("mission_mode", boolean)},
                      {"armed", vo.req("armed", boolean)}};
    }
    if (const json* v = o.find("upload")) {
      const Object uo(*v, o.ptr("upload"), {"planned_at", "items", "state", "error", "resent"});
      json u{{"planned_at", uo.req("planned_at", [](const json& x, const std::string& p) { return integer_in(x, p, 0, 1000000000); })},
             {"items", uo.req("items", [](const json& x, const std::string& p) { return integer_in(x, p, 0, 65535); })},
             {"state", uo.req("state", [](const json& x, const std::string& p) { return one_of(x, p, {"sending", "accepted", "failed"}); })}};
      if (const json* e = uo.find("error")) u["error"] = short_text(*e, uo.ptr("error"));
      if (const json* e = uo.find("resent")) u["resent"] = integer_in(*e, uo.ptr("resent"), 0, 1000000);
      if (u["state"] == "failed" && !u.contains("error")) fail(uo.ptr("error"), "is required when the upload failed");
      r["upload"] = std::move(u);
    }
    return r;
  } catch (const Bad& b) {
    return b.error;
  }
}

std::variant<PoseReport, ParamError> pose_from_json(const json& j, const Mission& m, const std::optional<GeoOrigin>& origin) {
  try {
    const Object o(j, "", {"agent", "position", "pose", "heading"});
    PoseReport r;
    r.agent = agent_of(o, m);
    const json* pos = o.find("position");
    const json* pose = o.find("pose");
    if ((pos != nullptr) == (pose != nullptr)) fail("/position", "give position (lat, lon) or pose (x, y): one of them");
    if (pose) {
      const Object po(*pose, o.ptr("pose"), {"x", "y"});
      r.pose_m = Vec2{po.req("x", num), po.req("y", num)};  // braces: x is read first
    } else {
      if (!origin) fail("/position", "needs the mission's origin (it has none): post pose {x, y} in metres instead");
      const Object po(*pos, o.ptr("position"), {"lat", "lon", "alt"});
      GeoPoint g;
      g.lat = po.req("lat", num);
      g.lon = po.req("lon", num);
      if (!(g.lat >= -90.0 && g.lat <= 90.0)) fail(po.ptr("lat"), "must be in [-90, 90] degrees");
      if (!(g.lon >= -180.0 && g.lon <= 180.0)) fail(po.ptr("lon"), "must be in [-180, 180] degrees");
      g.alt = origin->alt;
      po.opt("alt", g.alt, num);
      r.pose_m = EnuFrame(*origin).to_plane(g.lat, g.lon);
      if (!std::isfinite(r.pose_m.x()) || !std::isfinite(r.pose_m.y()) || r.pose_m.norm() > kMaxPoseDistanceM)
        fail("/position", "is more than 100 km from the mission's origin");
      r.position = g;
    }
    if (const json* h = o.find("heading")) {
      const double d = num(*h, o.ptr("heading"));
      if (!(d >= 0.0 && d < 360.0)) fail(o.ptr("heading"), "must be in [0, 360) degrees (compass, from north)");
      r.heading_deg = d;
    }
    return r;
  } catch (const Bad& b) {
    return b.error;
  }
}

}  // namespace unisat::api
