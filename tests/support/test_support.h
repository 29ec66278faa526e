// Shared fixtures of the engine tests.
#pragma once

#include "engine/models/mission.h"

namespace unisat::test {

/// A one-cluster mission around (600, 600) with the defaults of the science brief.
inline Mission small_mission(std::vector<double> cardinality = {0.2, 0.5, 0.3}, double cluster_sigma_m = 10.0) {
  Mission m;
  m.name = "test";
  Cluster c;
  c.name = "centre";
  GaussianSpatial g;
  g.mean_m = Vec2(600.0, 600.0);
  g.cov_m2 = Mat2::Identity() * cluster_sigma_m * cluster_sigma_m;
  c.spatial = g;
  c.cardinality = std::move(cardinality);
  m.prior.clusters.push_back(c);
  m.filter.particles = 500;
  return m;
}

inline Cluster gaussian_cluster(std::string name, Vec2 mean, double sigma, std::vector<double> rho) {
  Cluster c;
  c.name = std::move(name);
  c.spatial = GaussianSpatial{mean, Mat2::Identity() * sigma * sigma};
  c.cardinality = std::move(rho);
  return c;
}

/// A scan at time t from `agent` with detections `z`.
inline Scan scan_at(int t, Vec2 agent, std::vector<Vec2> z = {}) {
  Scan s;
  s.t = t;
  s.agent_m = agent;
  s.detections_m = std::move(z);
  return s;
}

/// The same scan from team member `agent`.
inline Scan agent_scan(int agent, int t, Vec2 at, std::vector<Vec2> z = {}) {
  Scan s = scan_at(t, at, std::move(z));
  s.agent = agent;
  return s;
}

}  // namespace unisat::test
