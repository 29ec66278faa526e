// The store's particle clouds (db/cloud_blob.h): quantised to their box within half a step,
// and thinned to the ticks where they move; and the packed tick messages (db/packed_text.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "db/cloud_blob.h"
#include "db/packed_text.h"
#include "tests/support/float_cloud.h"

using namespace unisat::db;

namespace {

/// A cloud of n points about (cx, cy), spread `s` metres, weights uneven and summing to 1.
std::vector<CloudPoint> cloud(std::mt19937& rng, int n, double cx, double cy, double s) {
  std::normal_distribution<double> g(0.0, s);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  std::vector<CloudPoint> pts(static_cast<std::size_t>(n));
  double sum = 0;
  for (auto& p : pts) {
    p = CloudPoint{static_cast<float>(cx + g(rng)), static_cast<float>(cy + g(rng)), static_cast<float>(u(rng))};
    sum += p.w;
  }
  for (auto& p : pts) p.w = static_cast<float>(p.w / sum);
  return pts;
}

}  // namespace

TEST_CASE("a stored cloud is its box and 6 bytes a point, every position within half a step", "[cloud_blob]") {
  std::mt19937 rng(33);
  const auto pts = cloud(rng, 256, 300, 900, 60);
  const std::string stored = quantise_cloud(unisat::test::float_blob(pts), 256);
  REQUIRE(stored.size() == 20 + 6 * 256);
  REQUIRE(stored.size() == stored_cloud_bytes(256));
  float x0 = pts[0].x, x1 = pts[0].x, y0 = pts[0].y, y1 = pts[0].y, w1 = 0;
  for (const auto& p : pts) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    w1 = std::max(w1, p.w);
  }
  const double step = std::max(x1 - x0, y1 - y0) / 65535.0;
  CHECK(position_error(stored) == Approx(step / 2));
  CHECK(step < 0.01);  // a cloud 360 m wide: millimetres
  const auto back = decode_cloud(stored, 256);
  REQUIRE(back.size() == pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    // Half a step, and float32's rounding of the result.
    CHECK(std::fabs(back[i].x - pts[i].x) <= step / 2 + 1e-4);
    CHECK(std::fabs(back[i].y - pts[i].y) <= step / 2 + 1e-4);
    CHECK(std::fabs(back[i].w - pts[i].w) <= w1 / 131070.0 + 1e-9);
  }
  // The box's corners come back exactly; float_cloud is decode_cloud as float32 triples.
  CHECK(std::count_if(back.begin(), back.end(), [&](const CloudPoint& p) { return p.x == x0; }) >= 1);
  CHECK(std::count_if(back.begin(), back.end(), [&](const CloudPoint& p) { return p.y == y1; }) >= 1);
  CHECK(float_cloud(stored, 256) == unisat::test::float_blob(back));
}

TEST_CASE("a cloud of one point, of equal weights, and blobs of the wrong size", "[cloud_blob]") {
  const std::string one = quantise_cloud(unisat::test::float_blob({{12.5f, -3.25f, 1.0f}}), 1);
  const auto p = decode_cloud(one, 1);
  REQUIRE(p.size() == 1);
  CHECK(p[0].x == 12.5f);
  CHECK(p[0].y == -3.25f);
  CHECK(p[0].w == 1.0f);
  const std::string even = quantise_cloud(unisat::test::float_blob({{0, 0, 0.25f}, {1, 1, 0.25f}, {2, 0, 0.25f}, {3, 1, 0.25f}}), 4);
  for (const auto& q : decode_cloud(even, 4)) CHECK(q.w == 0.25f);
  CHECK(quantise_cloud(std::string(11, '\0'), 1).empty());
  CHECK(decode_cloud(one, 2).empty());
  CHECK(float_cloud(one, 0).empty());
  CHECK(quantise_cloud("", 0).size() == 20);
  CHECK(decode_cloud(quantise_cloud("", 0), 0).empty());
}

TEST_CASE("the thinner stores a cloud when it is new, back, resized or moved, and what it skips stays within the tolerance",
          "[cloud_blob]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> walk(0.0, 0.1);  // Base's random walk: 0.1 m a tick
  auto pts = cloud(rng, 256, 600, 600, 40);
  const CloudTolerance tol;
  CloudThinner thinner(tol);
  int stored = 0;
  std::vector<CloudPoint> drawn;  // what a replay draws: the last stored cloud, decoded
  for (int t = 0; t < 300; ++t) {
    for (auto& p : pts) {
      p.x = static_cast<float>(p.x + walk(rng));
      p.y = static_cast<float>(p.y + walk(rng));
    }
    const auto kept = thinner.keep(t, {TickCloud{"c0:1", 256, unisat::test::float_blob(pts)}});
    if (t == 0) REQUIRE(kept.size() == 1);
    if (!kept.empty()) {
      ++stored;
      REQUIRE(kept[0].label == "c0:1");
      drawn = decode_cloud(kept[0].blob, kept[0].count);
    }
    double sum2 = 0, top = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = std::hypot(pts[i].x - drawn[i].x, pts[i].y - drawn[i].y);
      sum2 += d * d;
      top = std::max(top, d);
      CHECK(std::fabs(pts[i].w - drawn[i].w) <= tol.weight_share * 0.01);
    }
    CHECK(std::sqrt(sum2 / 256) <= tol.rms_m);
    CHECK(top <= tol.max_m);
  }
  // Diffusing by 0.1 m a tick, the cloud is stored every few tens of ticks, not every tick.
  CHECK(stored > 1);
  CHECK(stored < 300 / 10);

  // New labels, a label back after a tick without it, another size, a jump: all stored.
  CloudThinner th;
  const std::string a = unisat::test::float_blob(pts);
  CHECK(th.keep(0, {{"a", 256, a}, {"b", 256, a}}).size() == 2);
  CHECK(th.keep(1, {{"a", 256, a}, {"b", 256, a}}).empty());
  CHECK(th.keep(2, {{"a", 256, a}}).empty());  // b is gone
  const auto back = th.keep(3, {{"a", 256, a}, {"b", 256, a}});
  REQUIRE(back.size() == 1);
  CHECK(back[0].label == "b");
  auto fewer = pts;
  fewer.pop_back();
  CHECK(th.keep(4, {{"a", 255, unisat::test::float_blob(fewer)}, {"b", 256, a}}).size() == 1);
  auto jumped = pts;
  jumped[17].x += static_cast<float>(tol.max_m + 0.5);
  const auto moved = th.keep(5, {{"a", 255, unisat::test::float_blob(fewer)}, {"b", 256, unisat::test::float_blob(jumped)}});
  REQUIRE(moved.size() == 1);
  CHECK(moved[0].label == "b");
  auto reweighed = jumped;
  reweighed[3].w *= 1.5f;
  CHECK(th.keep(6, {{"a", 255, unisat::test::float_blob(fewer)}, {"b", 256, unisat::test::float_blob(reweighed)}}).size() == 1);
  // A skipped tick (a live mission's t may jump): stored again.
  CHECK(th.keep(8, {{"a", 255, unisat::test::float_blob(fewer)}, {"b", 256, unisat::test::float_blob(reweighed)}}).size() == 2);
}

TEST_CASE("a packed tick message unpacks to the same text, and a broken one is refused", "[cloud_blob]") {
  std::string text = R"({"type":"tick","t":3,"lmb":[)";
  for (int i = 0; i < 200; ++i) text += R"({"label":"c0:)" + std::to_string(i) + R"(","r":0.25},)";
  text += "{}]}";
  const std::string packed = pack_text(text);
  CHECK(packed.size() < text.size() / 4);
  CHECK(unpack_text(packed) == text);
  CHECK(pack_text("").empty());
  CHECK(unpack_text("") == std::string());
  CHECK_FALSE(unpack_text("abc"));
  std::string broken = packed;
  broken[broken.size() / 2] = static_cast<char>(broken[broken.size() / 2] ^ 0x5a);
  CHECK_FALSE(unpack_text(broken));
  std::string wrong_length = packed;
  wrong_length[0] = static_cast<char>(wrong_length[0] + 1);
  CHECK_FALSE(unpack_text(wrong_length));
}
