#include "engine/simulation/ground_truth.h"

namespace unisat {

int sample_cardinality(const std::vector<double>& pmf, Rng& rng) {
  double u = rng.uniform();
  for (std::size_t n = 0; n < pmf.size(); ++n) {
    if (u < pmf[n]) return static_cast<int>(n);
    u -= pmf[n];
  }
  for (std::size_t n = pmf.size(); n-- > 0;)
    if (pmf[n] > 0.0) return static_cast<int>(n);
  return 0;
}

std::vector<TruthObject> draw_truth(const PopulationPrior& truth, const MotionModel& motion,
                                    const Workspace& ws, Rng& rng) {
  std::vector<TruthObject> out;
  const double vs = motion.has_velocity() ? motion.params().velocity_sigma : 0.0;
  for (std::size_t c = 0; c < truth.clusters.size(); ++c) {
    const int n = sample_cardinality(truth.clusters[c].cardinality, rng);
    for (const Vec2& p : sample_n(truth.clusters[c].spatial, static_cast<std::size_t>(n), rng)) {
      TruthObject o;
      o.id = static_cast<int>(out.size());
      o.cluster = static_cast<int>(c);
      const Vec2 q = ws.clamp(p);
      o.state << q.x(), q.y(), vs * rng.normal(), vs * rng.normal();
      out.push_back(o);
    }
  }
  return out;
}

int apply_survival(std::vector<TruthObject>& objects, double survival, Rng& rng) {
  if (survival >= 1.0) return 0;
  const auto before = objects.size();
  std::erase_if(objects, [&](const TruthObject&) { return !(rng.uniform() < survival); });
  return static_cast<int>(before - objects.size());
}

void move_truth(std::vector<TruthObject>& objects, const MotionModel& motion, const Workspace& ws, Rng& rng) {
  for (auto& o : objects) {
    double px = o.state(0), py = o.state(1), vx = o.state(2), vy = o.state(3);
    motion.predict_particles({&px, 1}, {&py, 1}, {&vx, 1}, {&vy, 1}, rng);
    const Vec2 q = ws.clamp(Vec2(px, py));
    o.state << q.x(), q.y(), vx, vy;
  }
}

std::vector<Vec2> positions(const std::vector<TruthObject>& objects) {
  std::vector<Vec2> out;
  out.reserve(objects.size());
  for (const auto& o : objects) out.push_back(o.pos());
  return out;
}

}  // namespace unisat
