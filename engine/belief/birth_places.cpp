#include "engine/belief/birth_places.h"

#include <algorithm>

namespace unisat {

double BirthPlace::existence(double r_max) const {
  return given || scans_seen <= 0 ? r_max : std::min(r_max, static_cast<double>(starts) / scans_seen);
}

int learn_birth_place(std::vector<BirthPlace>& places, const Vec2& start_m, double merge_m,
                      std::size_t max_places) {
  int best = -1;
  double best_d = merge_m;
  for (std::size_t i = 0; i < places.size(); ++i) {
    const double d = (places[i].at_m - start_m).norm();
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) {
    if (places.size() >= max_places) return -1;
    places.push_back(BirthPlace{start_m, 1});
    return static_cast<int>(places.size()) - 1;
  }
  BirthPlace& p = places[static_cast<std::size_t>(best)];
  ++p.starts;
  if (!p.given) p.at_m += (start_m - p.at_m) / static_cast<double>(p.starts);
  return best;
}

}  // namespace unisat
