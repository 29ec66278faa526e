#include "engine/planning/coverage_path.h"

#include <algorithm>
#include <cmath>

namespace unisat {

int lawnmower_lanes(const Workspace& ws, double lane_spacing_m) {
  const Workspace::Bounds b = ws.bounds();
  return std::max(1, static_cast<int>(std::ceil((b.y_max - b.y_min) / lane_spacing_m)));
}

LaneBand team_lane_band(int lanes, int agent, int team) {
  lanes = std::max(1, lanes);
  team = std::max(1, team);
  if (team > lanes) return LaneBand{agent % lanes, 1};
  const int first = static_cast<int>(static_cast<long long>(agent) * lanes / team);
  const int end = static_cast<int>(static_cast<long long>(agent + 1) * lanes / team);
  return LaneBand{first, end - first};
}

std::vector<Vec2> lawnmower_waypoints(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                      int lane_visits) {
  return lawnmower_waypoints(ws, start, lane_spacing_m, lane_visits, LaneBand{0, lawnmower_lanes(ws, lane_spacing_m)});
}

std::vector<Vec2> lawnmower_waypoints(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                      int lane_visits, LaneBand band) {
  // Lane ends, alternating direction, lanes at y = y_min + spacing/2 + k * spacing.
  const Workspace::Bounds b = ws.bounds();
  const double half = lane_spacing_m / 2.0;
  const int lanes = lawnmower_lanes(ws, lane_spacing_m);
  const int lo = std::clamp(band.first, 0, lanes - 1);
  const int hi = std::clamp(band.first + std::max(1, band.count), lo + 1, lanes);  // one past the last
  int lane = std::clamp(static_cast<int>(std::floor((start.y() - b.y_min) / lane_spacing_m)), lo, hi - 1);
  int dir = 1;
  bool east = start.x() < (b.x_min + b.x_max) / 2.0;
  std::vector<Vec2> wp;
  Vec2 at = start;
  for (int k = 0; k < lane_visits; ++k) {
    const double y = std::min(b.y_max, b.y_min + half + lane * lane_spacing_m);
    if (const auto span = ws.span_at(y)) {
      wp.emplace_back(std::clamp(at.x(), span->first, span->second), y);
      wp.emplace_back(east ? span->second : span->first, y);
      at = wp.back();
    }
    east = !east;
    if (lane + dir < lo || lane + dir >= hi) dir = -dir;
    if (lane + dir >= lo && lane + dir < hi) lane += dir;  // a band of one lane flies it back and forth
  }
  return wp;
}

std::vector<Vec2> lawnmower_path(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                 double step_m, int steps) {
  // Enough waypoints for any number of steps: sweep up and down repeatedly.
  std::vector<Vec2> wp{start};
  for (const Vec2& p : lawnmower_waypoints(ws, start, lane_spacing_m, 4 * lawnmower_lanes(ws, lane_spacing_m) + 4))
    wp.push_back(p);
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  Vec2 pos = start;
  std::size_t next = 1;
  for (int s = 0; s < steps; ++s) {
    out.push_back(pos);
    double left = step_m;
    while (left > 0.0 && next < wp.size()) {
      const Vec2 d = wp[next] - pos;
      const double len = d.norm();
      if (len <= left) {
        pos = wp[next++];
        left -= len;
      } else {
        pos += d * (left / len);
        left = 0.0;
      }
    }
  }
  return out;
}

}  // namespace unisat
