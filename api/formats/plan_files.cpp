#include "api/formats/plan_files.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace unisat::api {
namespace {

using json = nlohmann::json;

struct Item {
  int command;
  GeoPoint at;
};

double round9(double deg) { return std::round(deg * 1e9) / 1e9; }

/// Takeoff at plan.from, then a waypoint per plan.waypoints, all at alt_m above home.
std::vector<Item> items(const EnuFrame& frame, const json& plan) {
  std::vector<Item> out;
  const auto at = [&frame](const json& p) {
    GeoPoint g = frame.from_plane(Vec2(p.at(0).get<double>(), p.at(1).get<double>()));
    g.lat = round9(g.lat);
    g.lon = round9(g.lon);
    return g;
  };
  out.push_back({kMavCmdNavTakeoff, at(plan.at("from"))});
  for (const json& w : plan.at("waypoints")) out.push_back({kMavCmdNavWaypoint, at(w)});
  return out;
}

GeoPoint home(const EnuFrame& frame, const json& plan) {
  const json& p = plan.at("from");
  GeoPoint g = frame.from_plane(Vec2(p.at(0).get<double>(), p.at(1).get<double>()));
  return {round9(g.lat), round9(g.lon), frame.origin().alt};
}

}  // namespace

json qgc_plan(const GeoOrigin& origin, const json& plan, double alt_m, double cruise_mps) {
  const EnuFrame frame(origin);
  const GeoPoint h = home(frame, plan);
  json list = json::array();
  int id = 1;
  for (const Item& it : items(frame, plan)) {
    list.push_back({{"type", "SimpleItem"},
                    {"autoContinue", true},
                    {"command", it.command},
                    {"doJumpId", id++},
                    {"frame", kMavFrameGlobalRelativeAlt},
                    {"params", json::array({0, 0, 0, nullptr, it.at.lat, it.at.lon, alt_m})},
                    {"Altitude", alt_m},
                    {"AltitudeMode", 1},
                    {"AMSLAltAboveTerrain", nullptr}});
  }
  return {{"fileType", "Plan"},
          {"version", 1},
          {"groundStation", "QGroundControl"},
          {"mission",
           {{"version", 2},
            {"firmwareType", 0},
            {"vehicleType", 2},
            {"cruiseSpeed", cruise_mps},
            {"hoverSpeed", cruise_mps},
            {"globalPlanAltitudeMode", 1},
            {"plannedHomePosition", json::array({h.lat, h.lon, h.alt})},
            {"items", std::move(list)}}},
          {"geoFence", {{"version", 2}, {"circles", json::array()}, {"polygons", json::array()}}},
          {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
}

std::string wpl_plan(const GeoOrigin& origin, const json& plan, double alt_m) {
  const EnuFrame frame(origin);
  std::string out = "QGC WPL 110\r\n";
  char line[256];
  const GeoPoint h = home(frame, plan);
  std::snprintf(line, sizeof line, "0\t1\t%d\t%d\t0\t0\t0\t0\t%.9f\t%.9f\t%.3f\t1\r\n", kMavFrameGlobal,
                kMavCmdNavWaypoint, h.lat, h.lon, h.alt);
  out += line;
  int index = 1;
  for (const Item& it : items(frame, plan)) {
    std::snprintf(line, sizeof line, "%d\t0\t%d\t%d\t0\t0\t0\t0\t%.9f\t%.9f\t%.3f\t1\r\n", index++,
                  kMavFrameGlobalRelativeAlt, it.command, it.at.lat, it.at.lon, alt_m);
    out += line;
  }
  return out;
}

json autopilot_waypoints(const GeoOrigin& origin, const json& plan) {
  const EnuFrame frame(origin);
  const std::vector<Item> all = items(frame, plan);
  json out = json::array();
  for (std::size_t i = all.size() > 1 ? 1 : 0; i < all.size(); ++i)
    out.push_back({{"lat", all[i].at.lat}, {"lon", all[i].at.lon}});
  return out;
}

}  // namespace unisat::api
