// Motion, sensor and agent models; the seeded generator; the sensor simulator.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/rng.h"
#include "engine/models/agent_model.h"
#include "engine/models/motion_model.h"
#include "engine/models/sensor_model.h"
#include "engine/simulation/sensor_simulator.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

TEST_CASE("the generator is seeded and its normals have unit variance", "[rng]") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) REQUIRE(a.next_u64() == b.next_u64());
  CHECK(a.next_u64() != c.next_u64());
  Rng r(1);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  CHECK_THAT(s / n, WithinAbs(0.0, 0.01));
  CHECK_THAT(s2 / n, WithinAbs(1.0, 0.01));
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform();
    REQUIRE((u >= 0.0 && u < 1.0));
    REQUIRE(r.below(7) < 7);
  }
}

TEST_CASE("the generator's normals follow the standard normal distribution, tails included", "[rng]") {
  // Kolmogorov-Smirnov against Phi on 200 000 draws (the 0.1% critical value is 1.95 / sqrt(n)),
  // and the tail beyond the ziggurat's base (R = 3.44) at its expected rate.
  Rng r(77);
  const int n = 200000;
  std::vector<double> x(n);
  int beyond3 = 0, beyond_r = 0;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = r.normal();
    beyond3 += std::abs(x[static_cast<std::size_t>(i)]) > 3.0 ? 1 : 0;
    beyond_r += std::abs(x[static_cast<std::size_t>(i)]) > 3.442619855899 ? 1 : 0;
  }
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi = 0.5 * std::erfc(-x[static_cast<std::size_t>(i)] / std::sqrt(2.0));
    d = std::max({d, std::abs(phi - static_cast<double>(i) / n), std::abs(phi - static_cast<double>(i + 1) / n)});
  }
  CHECK(d < 1.95 / std::sqrt(static_cast<double>(n)));
  // P(|X| > 3) = 0.0026998, P(|X| > R) = 0.00057607: within 4 binomial standard deviations.
  auto near = [&](int k, double p) { return std::abs(k - n * p) < 4.0 * std::sqrt(n * p * (1 - p)); };
  CHECK(near(beyond3, 0.0026998));
  CHECK(near(beyond_r, 0.00057607));
}

TEST_CASE("random walk and near-constant velocity predictions", "[motion]") {
  CHECK(MotionParams{}.sigma == 0.1);  // the default: objects that drift slowly
  MotionParams walk;
  walk.sigma = 1.0;
  MotionModel rw(walk);
  Gaussian g;
  g.mean << 1, 2, 0, 0;
  g.cov = Vec4(4, 4, 0, 0).asDiagonal();
  const Gaussian p = rw.predict(g);
  CHECK(p.mean == g.mean);
  CHECK_THAT(p.cov(0, 0), WithinAbs(5.0, 1e-12));
  CHECK_THAT(MotionModel(MotionParams{}).predict(g).cov(0, 0), WithinAbs(4.01, 1e-12));
  CHECK(p.cov(2, 2) == 0.0);

  MotionParams np;
  np.model = MotionKind::NearConstantVelocity;
  np.sigma = 0.5;
  np.dt = 2.0;
  MotionModel cv(np);
  Gaussian v;
  v.mean << 0, 0, 3, -1;
  v.cov = Mat4::Identity();
  const Gaussian q = cv.predict(v);
  CHECK_THAT(q.mean(0), WithinAbs(6.0, 1e-12));
  CHECK_THAT(q.mean(1), WithinAbs(-2.0, 1e-12));
  // P+ = F P F' + Q: var(px) = 1 + dt^2 + sigma^2 dt^3 / 3.
  CHECK_THAT(q.cov(0, 0), WithinAbs(1 + 4 + 0.25 * 8 / 3, 1e-12));
  CHECK_THAT(q.cov(0, 2), WithinAbs(2 + 0.25 * 2, 1e-12));

  // Sampled particles agree with the Kalman prediction.
  Rng rng(3);
  const std::size_t n = 100000;
  std::vector<double> px(n, 0.0), py(n, 0.0), vx(n, 3.0), vy(n, -1.0);
  cv.predict_particles(px, py, vx, vy, rng);
  double m = 0, s2 = 0;
  for (double x : px) m += x;
  m /= n;
  for (double x : px) s2 += (x - m) * (x - m);
  CHECK_THAT(m, WithinAbs(6.0, 0.02));
  CHECK_THAT(s2 / n, WithinAbs(cv.Q()(0, 0), 0.02));
}

TEST_CASE("the two-radius detection profile and the clutter density", "[sensor]") {
  SensorModel s(SensorParams{});
  CHECK(s.p_d_at_distance(0) == 0.8825);
  CHECK(s.p_d_at_distance(80) == 0.8825);
  CHECK_THAT(s.p_d_at_distance(100), WithinAbs(0.8825 / 2, 1e-15));
  CHECK(s.p_d_at_distance(120) == 0.0);
  CHECK(s.p_d_at_distance(500) == 0.0);
  CHECK_THAT(std::exp(s.log_kappa()), WithinAbs(0.01 / (M_PI * 120 * 120), 1e-18));
  SensorParams bad;
  bad.r_out = 50;
  REQUIRE(bad.validate());
  CHECK(bad.validate()->field == "/r_out");
  bad = SensorParams{};
  bad.clutter_rate = 0;
  CHECK(bad.validate()->field == "/clutter_rate");
  bad = SensorParams{};
  bad.p_d = std::nan("");
  CHECK(bad.validate()->field == "/p_d");
}

TEST_CASE("the agent has 13 actions and stays inside the workspace", "[agent]") {
  Workspace ws;
  AgentModel a(AgentParams{}, ws, 1.0);
  CHECK(a.num_actions() == 13);
  CHECK(a.step(Vec2(600, 600), 0) == Vec2(600, 600));
  const Vec2 e = a.step(Vec2(600, 600), 1);  // angle 0 = east: compass heading 90
  CHECK_THAT(e.x(), WithinAbs(610, 1e-12));
  CHECK_THAT(e.y(), WithinAbs(600, 1e-12));
  CHECK(a.action_name(1) == "heading 90");
  const Vec2 n = a.step(Vec2(600, 600), 4);  // angle 90 = north: compass heading 0
  CHECK_THAT(n.x(), WithinAbs(600, 1e-9));
  CHECK_THAT(n.y(), WithinAbs(610, 1e-12));
  CHECK(a.action_name(4) == "heading 0");
  CHECK(a.action_name(0) == "stay");
  const auto traj = a.trajectory(Vec2(5, 5), 7, 3);  // angle 180 = west (heading 270), clipped at x = 0
  REQUIRE(traj.size() == 3);
  CHECK(traj.back().x() == 0.0);
  AgentParams out;
  out.start_m = Vec2(-1, 3);
  CHECK(out.validate(ws)->field == "/start");
}

TEST_CASE("the simulated sensor detects with P_D and draws clutter in the disc", "[sensor]") {
  SensorParams p;
  p.clutter_rate = 2.0;
  SensorModel s(p);
  Rng rng(9);
  const std::vector<Vec2> objects{{100, 100}, {190, 100}, {500, 500}};  // in, at 90 m, outside
  int det[3] = {0, 0, 0}, clutter = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const auto sc = simulate_scan(k, Vec2(100, 100), objects, s, rng);
    for (std::size_t j = 0; j < sc.source.size(); ++j) {
      if (sc.source[j] >= 0) {
        ++det[sc.source[j]];
      } else {
        ++clutter;
        REQUIRE((sc.scan.detections_m[j] - Vec2(100, 100)).norm() <= 120.0);
      }
    }
  }
  CHECK_THAT(det[0] / double(n), WithinAbs(0.8825, 0.01));
  CHECK_THAT(det[1] / double(n), WithinAbs(0.8825 * 30 / 40, 0.01));
  CHECK(det[2] == 0);
  CHECK_THAT(clutter / double(n), WithinAbs(2.0, 0.05));
}

TEST_CASE("every action's name and compass heading are the bearing it flies, from north, clockwise", "[agent]") {
  // C2 tools read "heading" as a compass bearing (0 = north, 90 = east): the name a client
  // reads must be the direction the step goes, for any number of headings.
  Workspace ws;
  for (int headings : {1, 4, 7, 12, 36}) {
    AgentParams p;
    p.headings = headings;
    AgentModel a(p, ws, 1.0);
    for (Action k = 1; k < a.num_actions(); ++k) {
      const Vec2 d = a.step(Vec2(600, 600), k) - Vec2(600, 600);
      double bearing = std::atan2(d.x(), d.y()) * 180.0 / std::acos(-1.0);  // from north, clockwise
      if (bearing < 0) bearing += 360.0;
      if (bearing > 360.0 - 1e-9) bearing -= 360.0;
      INFO(headings << " headings, action " << k << ": " << a.action_name(k) << ", flies " << bearing);
      CHECK_THAT(a.compass_heading_deg(k), WithinAbs(bearing, 1e-9));
      CHECK(a.compass_heading_deg(k) >= 0.0);
      CHECK(a.compass_heading_deg(k) < 360.0);
      CHECK_THAT(std::stod(a.action_name(k).substr(8)), WithinAbs(bearing, 1e-3));
      CHECK(a.action_name(k).rfind("heading ", 0) == 0);
    }
  }
}
