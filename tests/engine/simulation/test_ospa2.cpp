// OSPA(2) (engine/ospa2.h): hand-computed cases, the incremental form against the batch form,
// and parameter validation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/simulation/ospa2.h"

using namespace unisat;

namespace {

/// A track existing at steps t0..t1 (inclusive) with position f(t).
TrackHistory track(std::string id, int t0, int t1, const std::function<Vec2(int)>& f) {
  TrackHistory h;
  h.id = std::move(id);
  for (int t = t0; t <= t1; ++t) h.points.push_back(TrackPoint{t, f(t)});
  return h;
}

TrackHistory still(std::string id, int t0, int t1, Vec2 pos) {
  return track(std::move(id), t0, t1, [pos](int) { return pos; });
}

Vec2 walk(int t) { return Vec2(3.0 * t, -2.0 * t + 7.0); }

using Tracks = std::vector<TrackHistory>;

}  // namespace

TEST_CASE("ospa2: empty sets and tracks outside the window give 0", "[ospa2]") {
  const Ospa2Params p;
  CHECK(ospa2_at({}, {}, 0, p) == 0.0);
  CHECK(ospa2_at({}, {}, 100, p) == 0.0);
  // Tracks that exist only before or after the window do not take part.
  const Tracks early = {still("a", 0, 5, Vec2(0, 0))};
  const Tracks late = {still("b", 40, 45, Vec2(0, 0))};
  CHECK(ospa2_at(early, late, 20, p) == 0.0);  // window 11..20
  CHECK(ospa2_at(late, early, 20, p) == 0.0);
}

TEST_CASE("ospa2: one track against none is the cut-off", "[ospa2]") {
  Ospa2Params p;
  const Tracks one = {track("a", 0, 9, walk)};
  CHECK(ospa2_at(one, {}, 9, p) == 50.0);
  CHECK(ospa2_at({}, one, 9, p) == 50.0);
  CHECK(ospa2_at(one, {}, 0, p) == 50.0);  // a single point inside the window is enough
  p.order = 2.0;
  CHECK(ospa2_at(one, {}, 9, p) == Approx(50.0).epsilon(1e-15));
}

TEST_CASE("ospa2: a truth and an estimate farther apart than c give c", "[ospa2]") {
  const Ospa2Params p;
  const Tracks x = {still("a", 0, 9, Vec2(0, 0))};
  const Tracks y = {still("b", 0, 9, Vec2(100, 0))};
  CHECK(ospa2_at(x, y, 9, p) == 50.0);
}

TEST_CASE("ospa2: identical tracks give 0", "[ospa2]") {
  const Ospa2Params p;
  const Tracks x = {track("a", 0, 30, walk), still("b", 5, 20, Vec2(4, 4))};
  const Tracks y = {still("q", 5, 20, Vec2(4, 4)), track("p", 0, 30, walk)};
  for (int t = 0; t < 35; ++t) CHECK(ospa2_at(x, y, t, p) == 0.0);
}

TEST_CASE("ospa2: a constant offset d < c gives d", "[ospa2]") {
  const Ospa2Params p;
  const Tracks x = {track("a", 0, 20, walk)};
  const Tracks y = {track("b", 0, 20, [](int t) -> Vec2 { return walk(t) + Vec2(3.0, 4.0); })};  // d = 5
  for (int t = 0; t <= 20; ++t) CHECK(ospa2_at(x, y, t, p) == Approx(5.0).epsilon(1e-14));
  Ospa2Params p3 = p;
  p3.order = 3.0;  // one pair: the order does not matter
  CHECK(ospa2_at(x, y, 15, p3) == Approx(5.0).epsilon(1e-14));
}

TEST_CASE("ospa2: a late estimate pays c for each step it misses", "[ospa2]") {
  // Truth at steps 0..9, estimate (offset d = 4) from step k = 3; window 0..9 at t = 9:
  // base distance = (k c + (W - k) d) / W = (3 * 50 + 7 * 4) / 10 = 17.8.
  const Ospa2Params p;
  const Tracks x = {track("a", 0, 9, walk)};
  const Tracks y = {track("b", 3, 9, [](int t) -> Vec2 { return walk(t) + Vec2(0.0, 4.0); })};
  CHECK(ospa2_at(x, y, 9, p) == Approx(17.8).epsilon(1e-14));
  // At t = 4 (window -5..4): steps 0..4 of which 0..2 truth only: (3 * 50 + 2 * 4) / 5 = 31.6.
  CHECK(ospa2_at(x, y, 4, p) == Approx(31.6).epsilon(1e-14));
  // Once the window has moved past the gap (t = 12, window 3..12) only the offset remains.
  CHECK(ospa2_at(x, y, 12, p) == Approx(4.0).epsilon(1e-14));
}

TEST_CASE("ospa2: a false track beside a perfect one", "[ospa2]") {
  Ospa2Params p;
  const Tracks x = {track("a", 0, 9, walk)};
  const Tracks y = {track("a'", 0, 9, walk), still("false", 0, 9, Vec2(500, 500))};
  // n = 2, m = 1: ((0 + c^p) / 2)^(1/p).
  CHECK(ospa2_at(x, y, 9, p) == 25.0);
  CHECK(ospa2_at(y, x, 9, p) == 25.0);
  p.order = 2.0;
  CHECK(ospa2_at(x, y, 9, p) == Approx(50.0 / std::sqrt(2.0)).epsilon(1e-14));
  // With the matched estimate offset by d = 10: sqrt((10^2 + 50^2) / 2) = sqrt(1300).
  const Tracks y10 = {track("a'", 0, 9, [](int t) -> Vec2 { return walk(t) + Vec2(6.0, 8.0); }),
                      still("false", 0, 9, Vec2(500, 500))};
  CHECK(ospa2_at(x, y10, 9, p) == Approx(std::sqrt(1300.0)).epsilon(1e-14));
  p.order = 1.0;
  CHECK(ospa2_at(x, y10, 9, p) == Approx(30.0).epsilon(1e-14));  // (10 + 50) / 2
}

TEST_CASE("ospa2: the window slides past the end of tracks", "[ospa2]") {
  Ospa2Params p;
  p.window = 10;
  // Truth at 0..4, the estimate (exact) at 0..6: two steps of c once the truth has ended.
  const Tracks x = {still("a", 0, 4, Vec2(1, 1))};
  const Tracks y = {still("b", 0, 6, Vec2(1, 1))};
  CHECK(ospa2_at(x, y, 4, p) == 0.0);
  CHECK(ospa2_at(x, y, 9, p) == Approx(100.0 / 7.0).epsilon(1e-14));   // window 0..9: (0*5 + 2c) / 7
  CHECK(ospa2_at(x, y, 13, p) == Approx(100.0 / 3.0).epsilon(1e-14));  // window 4..13: steps 4, 5, 6
  CHECK(ospa2_at(x, y, 14, p) == 50.0);  // window 5..14: only the estimate is left
  CHECK(ospa2_at(x, y, 16, p) == 0.0);   // window 7..16: neither
  const auto curve = ospa2_curve(x, y, 18, p);
  REQUIRE(curve.size() == 18);
  CHECK(curve[13] == ospa2_at(x, y, 13, p));
  CHECK(curve[17] == 0.0);
  CHECK(ospa2_curve(x, y, 0, p).empty());
}

TEST_CASE("ospa2: the assignment is the optimal one", "[ospa2]") {
  const Ospa2Params p;
  SECTION("two crossing tracks, each followed at 2 m") {
    const Tracks x = {track("A", 0, 9, [](int t) { return Vec2(10.0 * t, 0.0); }),
                      track("B", 0, 9, [](int t) { return Vec2(90.0 - 10.0 * t, 0.0); })};
    // The estimate of B is listed (and named) first.
    const Tracks y = {track("1", 0, 9, [](int t) { return Vec2(90.0 - 10.0 * t, -2.0); }),
                      track("2", 0, 9, [](int t) { return Vec2(10.0 * t, 2.0); })};
    CHECK(ospa2_at(x, y, 9, p) == Approx(2.0).epsilon(1e-14));
  }
  SECTION("the greedy pairing is not the optimum") {
    // On a line: y2 = 0, x1 = 2, y1 = 3, x2 = 6. Greedy x1-y1 (1) then x2-y2 (6) gives 7 / 2;
    // the optimum x1-y2 (2) and x2-y1 (3) gives 5 / 2.
    const Tracks x = {still("x1", 0, 9, Vec2(2, 0)), still("x2", 0, 9, Vec2(6, 0))};
    const Tracks y = {still("y1", 0, 9, Vec2(3, 0)), still("y2", 0, 9, Vec2(0, 0))};
    CHECK(ospa2_at(x, y, 9, p) == Approx(2.5).epsilon(1e-14));
    CHECK(ospa2_at(y, x, 9, p) == Approx(2.5).epsilon(1e-14));
  }
}

namespace {

/// Random tracks over 0..T-1: random start and end, a random walk, and (when `gaps`) some
/// steps missing inside their life.
Tracks random_tracks(std::mt19937& rng, const std::string& prefix, int count, int T, bool gaps) {
  std::uniform_int_distribution<int> time(0, T - 1);
  std::normal_distribution<double> step(0.0, 8.0);
  std::uniform_real_distribution<double> where(0.0, 200.0), u01(0.0, 1.0);
  Tracks out;
  for (int k = 0; k < count; ++k) {
    int a = time(rng), b = time(rng);
    if (a > b) std::swap(a, b);
    TrackHistory h;
    h.id = prefix + std::to_string(k);
    Vec2 pos(where(rng), where(rng));
    for (int t = a; t <= b; ++t) {
      pos += Vec2(step(rng), step(rng));
      if (!gaps || u01(rng) > 0.2) h.points.push_back(TrackPoint{t, pos});
    }
    out.push_back(std::move(h));
  }
  return out;
}

/// The points of step t, by id, in a shuffled order.
std::vector<std::pair<std::string, Vec2>> at_step(const Tracks& tracks, int t, std::mt19937& rng) {
  std::vector<std::pair<std::string, Vec2>> out;
  for (const auto& tr : tracks)
    for (const auto& q : tr.points)
      if (q.t == t) out.emplace_back(tr.id, q.pos_m);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

}  // namespace

TEST_CASE("ospa2: the accumulator gives exactly the values of the curve", "[ospa2]") {
  std::mt19937 rng(20170811);
  const double cutoffs[] = {50.0, 20.0, 300.0};
  const double orders[] = {1.0, 2.0, 3.5};
  const int windows[] = {1, 3, 10, 25};
  for (int run = 0; run < 60; ++run) {
    Ospa2Params p;
    p.cutoff_m = cutoffs[run % 3];
    p.order = orders[(run / 3) % 3];
    p.window = windows[(run / 9) % 4];
    const int T = 20 + run;
    const Tracks x = random_tracks(rng, "x", static_cast<int>(rng() % 7), T, run % 2 == 1);
    const Tracks y = random_tracks(rng, "y", static_cast<int>(rng() % 9), T, run % 3 == 1);
    const auto curve = ospa2_curve(x, y, T, p);
    REQUIRE(curve.size() == static_cast<std::size_t>(T));

    Ospa2Accumulator acc(p);
    CHECK(acc.value() == 0.0);
    Ospa2Accumulator sparse(p);  // only fed the steps with points: skipped steps are empty ones
    for (int t = 0; t < T; ++t) {
      INFO("run " << run << ", t " << t);
      const auto xs = at_step(x, t, rng);
      const auto ys = at_step(y, t, rng);
      acc.add_step(t, xs, ys);
      REQUIRE(acc.value() == curve[static_cast<std::size_t>(t)]);
      REQUIRE(ospa2_at(x, y, t, p) == curve[static_cast<std::size_t>(t)]);
      if (!xs.empty() || !ys.empty()) {
        sparse.add_step(t, xs, ys);
        REQUIRE(sparse.value() == curve[static_cast<std::size_t>(t)]);
      }
      // Properties: in [0, c], and symmetric up to rounding.
      CHECK(curve[static_cast<std::size_t>(t)] >= 0.0);
      CHECK(curve[static_cast<std::size_t>(t)] <= p.cutoff_m);
      CHECK(ospa2_at(y, x, t, p) == Approx(curve[static_cast<std::size_t>(t)]).epsilon(1e-12).margin(1e-12));
      // Memory: only the tracks with a point inside the window are held.
      std::size_t alive = 0;
      for (const auto* set : {&x, &y})
        for (const auto& tr : *set)
          alive += std::any_of(tr.points.begin(), tr.points.end(),
                               [&](const TrackPoint& q) { return q.t <= t && q.t > t - p.window; })
                       ? 1
                       : 0;
      REQUIRE(acc.tracks_held() == alive);
    }
  }
}

namespace {

std::string name(char prefix, int k) {
  std::string s(1, prefix);
  s += std::to_string(k);
  return s;
}

}  // namespace

TEST_CASE("ospa2: the accumulator forgets what leaves the window", "[ospa2]") {
  Ospa2Params p;
  p.window = 5;
  Ospa2Accumulator acc(p);
  // 1000 steps, a new short-lived track every step: at most `window` tracks are ever held.
  for (int t = 0; t < 1000; ++t) {
    acc.add_step(t, {{name('x', t), Vec2(t, 0)}}, {{name('y', t), Vec2(t, 1)}});
    CHECK(acc.tracks_held() <= 2u * 5u);
  }
  CHECK(acc.value() == Approx(1.0).epsilon(1e-14));
  acc.add_step(2000, {}, {});
  CHECK(acc.tracks_held() == 0);
  CHECK(acc.value() == 0.0);
}

TEST_CASE("ospa2: parameter validation names the field", "[ospa2]") {
  CHECK(!Ospa2Params{}.validate());
  const double nan = std::nan("");
  const double inf = INFINITY;
  const auto field = [](Ospa2Params p) { return p.validate() ? p.validate()->field : std::string("ok"); };
  CHECK(field({0.0, 1.0, 10}) == "/cutoff");
  CHECK(field({-5.0, 1.0, 10}) == "/cutoff");
  CHECK(field({nan, 1.0, 10}) == "/cutoff");
  CHECK(field({inf, 1.0, 10}) == "/cutoff");
  CHECK(field({50.0, 0.5, 10}) == "/order");
  CHECK(field({50.0, nan, 10}) == "/order");
  CHECK(field({50.0, inf, 10}) == "/order");
  CHECK(field({50.0, 1.0, 0}) == "/window");
  CHECK(field({50.0, 1.0, -3}) == "/window");
  CHECK(field({1e-3, 7.5, 1}) == "ok");
}
