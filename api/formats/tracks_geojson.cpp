#include "api/formats/tracks_geojson.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "api/wire/json_reader.h"
#include "api/wire/tick_team.h"
#include "engine/models/polygon.h"
#include "engine/models/workspace.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;
using json_reader::Bad;
using json_reader::fail;
using Ring = std::vector<Vec2>;

/// A number of a stored message: null (how nlohmann writes a NaN) is a NaN.
double number(const json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
Vec2 vec2(const json& v) { return {number(v.at(0)), number(v.at(1))}; }
Mat2 mat2(const json& v) {
  Mat2 m;
  m << number(v.at(0).at(0)), number(v.at(0).at(1)), number(v.at(1).at(0)), number(v.at(1).at(1));
  return m;
}
bool finite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

double round9(double deg) { return std::round(deg * 1e9) / 1e9; }

json position(const EnuFrame& frame, const Vec2& p) {
  const GeoPoint g = frame.from_plane(p);
  return json::array({round9(g.lon), round9(g.lat)});
}

json positions(const EnuFrame& frame, const Ring& pts) {
  json out = json::array();
  for (const Vec2& p : pts) out.push_back(position(frame, p));
  return out;
}

/// An open ring made counter-clockwise and closed.
Ring closed_ccw(Ring v) {
  if (polygon_signed_area(v) < 0.0) std::reverse(v.begin(), v.end());
  if (!v.empty()) v.push_back(v.front());
  return v;
}

json feature(json geometry, json properties) {
  return {{"type", "Feature"},
          {"geometry", std::move(geometry)},
          {"properties", std::move(properties)}};
}
json polygon(const EnuFrame& frame, const Ring& closed) {
  return {{"type", "Polygon"}, {"coordinates", json::array({positions(frame, closed)})}};
}
json collection(json features) {
  return {{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

/// The closed rings drawing a spatial density of the definition (a mixture: all its parts').
void density_rings(const json& s, std::vector<Ring>& out) {
  const std::string& type = s.at("type").get_ref<const std::string&>();
  if (type == "gaussian") {
    Ring r =
        covariance_ellipse(vec2(s.at("mean")), mat2(s.at("cov")), kEllipseSigmas, kEllipseVertices);
    if (!r.empty()) out.push_back(std::move(r));
  } else if (type == "uniform_polygon") {
    Ring v;
    for (const json& p : s.at("vertices")) v.push_back(vec2(p));
    out.push_back(closed_ccw(std::move(v)));
  } else if (type == "grid") {
    const Vec2 o = s.contains("origin") ? vec2(s.at("origin")) : Vec2::Zero();
    const double cell = s.contains("cell") ? number(s.at("cell")) : 10.0;
    const json& w = s.at("weights");
    const double width = cell * static_cast<double>(w.at(0).size());
    const double height = cell * static_cast<double>(w.size());
    out.push_back(
        closed_ccw({o, o + Vec2(width, 0.0), o + Vec2(width, height), o + Vec2(0.0, height)}));
  } else if (type == "mixture") {
    for (const json& c : s.at("components")) density_rings(c.at("spatial"), out);
  }
}

json cluster_feature(const EnuFrame& frame, const json& c, std::size_t i) {
  const json& s = c.at("spatial");
  std::vector<Ring> rings;
  density_rings(s, rings);
  json geometry;  // null when there is nothing to draw
  if (s.at("type") == "mixture") {
    json polys = json::array();
    for (const Ring& r : rings) polys.push_back(json::array({positions(frame, r)}));
    geometry = {{"type", "MultiPolygon"}, {"coordinates", std::move(polys)}};
  } else if (!rings.empty()) {
    geometry = polygon(frame, rings.front());
  }
  json props{{"role", "cluster"},
             {"name", c.contains("name") ? c.at("name") : json("cluster" + std::to_string(i))},
             {"type", s.at("type")}};
  if (s.at("type") == "gaussian") props["sigma"] = kEllipseSigmas;
  return feature(std::move(geometry), std::move(props));
}

json path_line(const EnuFrame& frame, Ring pts) {
  if (pts.empty()) return nullptr;
  if (pts.size() == 1) pts.push_back(pts.front());  // a LineString has two positions or more
  return {{"type", "LineString"}, {"coordinates", positions(frame, pts)}};
}

// ---- import ----

/// [lon, lat] or [lon, lat, height] (the height is not used).
std::array<double, 2> lon_lat(const json& p, const std::string& at) {
  json_reader::array(p, at);
  if (p.size() != 2 && p.size() != 3)
    fail(at, "must be a position [lon, lat] or [lon, lat, height]");
  const double lon = json_reader::num(p[0], at + "/0");
  const double lat = json_reader::num(p[1], at + "/1");
  if (p.size() == 3) json_reader::num(p[2], at + "/2");
  if (lon < -180.0 || lon > 180.0)
    fail(at + "/0", "must be a longitude in -180..180 (degrees east)");
  if (lat < -90.0 || lat > 90.0) fail(at + "/1", "must be a latitude in -90..90 (degrees north)");
  return {lon, lat};
}

/// The "type" of a GeoJSON object at `at`.
std::string type_of(const json& o, const std::string& at, const char* what) {
  if (!o.is_object()) fail(at, std::string("must be ") + what + ", not " + json_reader::kind(o));
  const auto it = o.find("type");
  if (it == o.end()) fail(at + "/type", "is required");
  return json_reader::str(*it, at + "/type");
}

/// The Polygon of the document: itself, a Feature's geometry, or a FeatureCollection's first
/// feature's; `at` becomes its pointer. Foreign members are allowed (RFC 7946 6.1).
const json& polygon_geometry(const json& j, std::string& at) {
  std::string type = type_of(j, at, "a GeoJSON Polygon, Feature or FeatureCollection");
  const json* g = &j;
  if (type == "FeatureCollection") {
    const auto it = j.find("features");
    if (it == j.end()) fail("/features", "is required");
    json_reader::array(*it, "/features");
    if (it->empty())
      fail("/features", "is empty: its first feature must be the search area's Polygon");
    at = "/features/0";
    g = &(*it)[0];
    type = type_of(*g, at, "a Feature");
    if (type != "Feature") fail(at + "/type", "must be \"Feature\" (got \"" + type + "\")");
  }
  if (type == "Feature") {
    const auto it = g->find("geometry");
    if (it == g->end()) fail(at + "/geometry", "is required");
    g = &*it;
    at += "/geometry";
    type = type_of(*g, at, "a Polygon geometry");
  } else if (g == &j && type != "Polygon") {
    fail("/type", "must be \"Polygon\", \"Feature\" or \"FeatureCollection\" (got \"" + type +
                      "\"): the search area is one polygon");
  }
  if (type != "Polygon")
    fail(at + "/type",
         "must be \"Polygon\" (got \"" + type + "\"): the search area is one polygon");
  return *g;
}

struct LocalArea {
  GeoOrigin origin;
  Ring v;
};

/// The search area in metres about `origin`, or (nullopt) about the south-west corner of its
/// bounding box there: the frame at its first vertex places the corner, and the frame at the
/// corner gives the vertices, moved by the residual (micrometres) to make the corner exactly 0.
LocalArea read_search_area(const std::optional<GeoOrigin>& origin, const json& j) {
  std::string at;
  const json& g = polygon_geometry(j, at);
  const std::string cat = at + "/coordinates";
  if (!g.contains("coordinates")) fail(cat, "is required");
  const json& rings = json_reader::array(g.at("coordinates"), cat);
  if (rings.empty()) fail(cat, "must hold the polygon's exterior ring");
  if (rings.size() > 1) fail(cat + "/1", "is a hole: polygons with holes are not supported");
  const std::string rat = cat + "/0";
  const json& ring = json_reader::array(rings[0], rat, kMaxImportVertices + 1);
  if (ring.size() < 4) fail(rat, "must have at least 4 positions (a closed ring of 3 vertices)");
  std::vector<std::array<double, 2>> ll;
  for (std::size_t i = 0; i < ring.size(); ++i)
    ll.push_back(lon_lat(ring[i], json_reader::at_index(rat, i)));
  if (ll.back() != ll.front())
    fail(json_reader::at_index(rat, ring.size() - 1),
         "must equal the first position (RFC 7946: a ring is closed)");
  // The distinct vertices (consecutive repeats dropped, the closing position too), with the
  // index of each in the ring.
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i + 1 < ll.size(); ++i)
    if (index.empty() || ll[i] != ll[index.back()]) index.push_back(i);
  while (index.size() > 1 && ll[index.back()] == ll.front()) index.pop_back();
  auto local = [&](const EnuFrame& frame) {
    Ring v;
    for (std::size_t i : index) {
      const Vec2 p = frame.to_plane(ll[i][1], ll[i][0]);
      if (!finite(p) || p.norm() > kMaxImportRangeM)
        fail(json_reader::at_index(rat, i), "is more than 100 km from the mission's origin");
      v.push_back(p);
    }
    return v;
  };
  auto lower_left = [](const Ring& v) {
    Vec2 m = v.front();
    for (const Vec2& p : v) m = m.cwiseMin(p);
    return m;
  };
  LocalArea area;
  if (origin) {
    area.origin = *origin;
    area.v = local(EnuFrame(*origin));
  } else {
    const EnuFrame first(GeoOrigin{ll[0][1], ll[0][0], 0.0});
    const GeoPoint corner = first.from_plane(lower_left(local(first)));
    area.origin = GeoOrigin{corner.lat, corner.lon, 0.0};
    area.v = local(EnuFrame(area.origin));
    const Vec2 residual = lower_left(area.v);
    for (Vec2& p : area.v) p -= residual;
  }
  Ring& v = area.v;
  const std::size_t n = v.size();
  if (n < 3) fail(rat, "has fewer than 3 distinct vertices");
  auto edge = [&](std::size_t k) {
    return "the edge from position " + std::to_string(index[k]) + " to " +
           std::to_string(k + 1 < n ? index[k + 1] : ll.size() - 1);
  };
  const SimplicityCheck simple = polygon_simplicity(v);
  if (simple.kind == Simplicity::TooIntricate)
    fail(rat, "is too intricate to check for self-intersection (more than " +
                  std::to_string(kMaxEdgePairTests) + " pairs of edges overlap, east-west and north-south); simplify it");
  if (simple.kind == Simplicity::SelfIntersecting) {
    const std::size_t a = simple.edge_a, b = simple.edge_b;
    if (b == a + 1 || (a == 0 && b == n - 1))  // adjacent: a fold at their shared vertex
      fail(json_reader::at_index(rat, index[b == a + 1 ? b : 0]),
           "is where the ring folds back on itself: the polygon must be simple");
    fail(json_reader::at_index(rat, index[a]),
         "starts " + edge(a) + ", which meets " + edge(b) + ": the polygon must be simple");
  }
  if (!(std::abs(polygon_signed_area(v)) > 0.0)) fail(rat, "has zero area");
  if (polygon_signed_area(v) < 0.0) std::reverse(v.begin(), v.end());
  return area;
}

std::vector<std::array<double, 2>> pairs(const Ring& v) {
  std::vector<std::array<double, 2>> out;
  out.reserve(v.size());
  for (const Vec2& p : v) out.push_back({p.x(), p.y()});
  return out;
}

}  // namespace

std::vector<Vec2> covariance_ellipse(const Vec2& mean_m, const Mat2& cov_m2, double sigmas,
                                     int vertices) {
  // Closed-form eigen-decomposition of the symmetric part [[a, b], [b, d]]: the major axis at
  // phi = atan2(2b, a - d) / 2, lambda = (a + d) / 2 +- sqrt(((a - d) / 2)^2 + b^2).
  const double a = cov_m2(0, 0), d = cov_m2(1, 1), b = (cov_m2(0, 1) + cov_m2(1, 0)) / 2.0;
  if (!finite(mean_m) || !std::isfinite(a) || !std::isfinite(b) || !std::isfinite(d) ||
      vertices < 3)
    return {};
  const double half_tr = (a + d) / 2.0, r = std::hypot((a - d) / 2.0, b);
  const double l_major = half_tr + r, l_minor = half_tr - r;
  if (!(l_minor > 0.0)) return {};
  const double phi = std::atan2(2.0 * b, a - d) / 2.0;
  const Vec2 major = sigmas * std::sqrt(l_major) * Vec2(std::cos(phi), std::sin(phi));
  const Vec2 minor = sigmas * std::sqrt(l_minor) * Vec2(-std::sin(phi), std::cos(phi));
  std::vector<Vec2> ring;
  ring.reserve(static_cast<std::size_t>(vertices) + 1);
  for (int i = 0; i < vertices; ++i) {
    const double t = 2.0 * std::numbers::pi * i / vertices;
    ring.push_back(mean_m + std::cos(t) * major +
                   std::sin(t) * minor);  // CCW: minor = major turned 90 deg
  }
  ring.push_back(ring.front());
  return ring;
}

json tracks_geojson(const GeoOrigin& origin, const json& tick, const json& definition) {
  const EnuFrame frame(origin);
  json features = json::array();
  const json& ws = definition.at("workspace");
  const Workspace defaults;
  const double w = ws.contains("width") ? number(ws.at("width")) : defaults.width_m;
  const double h = ws.contains("height") ? number(ws.at("height")) : defaults.height_m;
  Ring area{Vec2(0.0, 0.0), Vec2(w, 0.0), Vec2(w, h), Vec2(0.0, h)};
  if (const auto b = ws.find("boundary"); b != ws.end()) {
    area.clear();
    for (const json& p : *b) area.push_back(vec2(p));
  }
  features.push_back(feature(polygon(frame, closed_ccw(std::move(area))), {{"role", "search_area"}}));
  if (const auto it = definition.find("clusters"); it != definition.end()) {
    for (std::size_t i = 0; i < it->size(); ++i)
      features.push_back(cluster_feature(frame, (*it)[i], i));
  }
  for (const json& e : tick.at("estimates")) {
    const Vec2 mean = vec2(e.at("mean"));
    json point =
        finite(mean) ? json{{"type", "Point"}, {"coordinates", position(frame, mean)}} : json();
    features.push_back(feature(std::move(point), {{"role", "estimate"},
                                                  {"label", e.at("label")},
                                                  {"kind", e.at("kind")},
                                                  {"r", e.at("r")},
                                                  {"cov", e.at("cov")},
                                                  {"t", tick.at("t")}}));
    const Ring ring = covariance_ellipse(mean, mat2(e.at("cov")), kEllipseSigmas, kEllipseVertices);
    if (ring.empty()) continue;
    features.push_back(feature(polygon(frame, ring), {{"role", "ellipse"},
                                                      {"label", e.at("label")},
                                                      {"kind", "ellipse"},
                                                      {"sigma", kEllipseSigmas}}));
  }
  for (const TickAircraft& a : tick_aircraft(tick)) {
    json point = finite(a.pos) ? json{{"type", "Point"}, {"coordinates", position(frame, a.pos)}} : json();
    features.push_back(
        feature(std::move(point), {{"role", "agent"}, {"name", a.name}, {"action_name", a.action_name}, {"t", tick.at("t")}}));
  }
  return collection(std::move(features));
}

namespace {

/// The features of one plan; `agent` names its aircraft in each (a team's), or is empty.
void plan_features(const EnuFrame& frame, const json& plan, const std::string& agent, json& features) {
  if (plan.is_null()) return;
  const auto with_agent = [&](json props) {
    if (!agent.empty()) props["agent"] = agent;
    return props;
  };
  Ring chosen{vec2(plan.at("from"))};
  for (const json& p : plan.at("waypoints")) chosen.push_back(vec2(p));
  features.push_back(feature(path_line(frame, std::move(chosen)), with_agent({{"role", "plan"},
                                                                              {"planned_at", plan.at("planned_at")},
                                                                              {"action", plan.at("best")},
                                                                              {"action_name", plan.at("action_name")}})));
  for (const json& c : plan.at("candidates")) {
    Ring path;
    for (const json& p : c.at("path")) path.push_back(vec2(p));
    features.push_back(feature(path_line(frame, std::move(path)), with_agent({{"role", "candidate"},
                                                                              {"action", c.at("action")},
                                                                              {"action_name", c.at("action_name")},
                                                                              {"value", c.at("value")},
                                                                              {"chosen", c.at("action") == plan.at("best")}})));
  }
}

}  // namespace

json plan_geojson(const GeoOrigin& origin, const json& tick) {
  json features = json::array();
  const EnuFrame frame(origin);
  if (tick.contains("agents")) {
    for (const TickAircraft& a : tick_aircraft(tick)) plan_features(frame, *a.plan, a.name, features);
  } else {
    plan_features(frame, tick.at("plan"), "", features);
  }
  return collection(std::move(features));
}

std::variant<std::vector<std::array<double, 2>>, ParamError> search_area_from_geojson(
    const GeoOrigin& origin, const json& j) {
  try {
    return pairs(read_search_area(origin, j).v);
  } catch (const Bad& b) {
    return b.error;
  }
}

std::variant<SearchArea, ParamError> search_area_at_corner_from_geojson(const json& j) {
  try {
    LocalArea a = read_search_area(std::nullopt, j);
    return SearchArea{a.origin, pairs(a.v)};
  } catch (const Bad& b) {
    return b.error;
  }
}

}  // namespace unisat::api
