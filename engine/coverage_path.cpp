#include "engine/coverage_path.h"

#include <algorithm>
#include <cmath>

namespace unisat {

std::vector<Vec2> lawnmower_path(const Workspace& ws, const Vec2& start, double lane_spacing_m,
                                 double step_m, int steps) {
  // Waypoints: lane ends, alternating direction, lanes at y = spacing/2 + k * spacing.
  std::vector<Vec2> wp{start};
  const double half = lane_spacing_m / 2.0;
  const int lanes = std::max(1, static_cast<int>(std::ceil(ws.height_m / lane_spacing_m)));
  int lane = std::clamp(static_cast<int>(std::floor(start.y() / lane_spacing_m)), 0, lanes - 1);
  int dir = 1;
  bool east = start.x() < ws.width_m / 2.0;
  // Enough waypoints for any number of steps: sweep up and down repeatedly.
  for (int k = 0; k < 4 * lanes + 4; ++k) {
    const double y = std::min(ws.height_m, half + lane * lane_spacing_m);
    wp.emplace_back(wp.back().x(), y);
    wp.emplace_back(east ? ws.width_m : 0.0, y);
    east = !east;
    if (lane + dir < 0 || lane + dir >= lanes) dir = -dir;
    lane += dir;
  }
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
