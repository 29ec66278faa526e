// OSPA per step (engine/simulation/ospa.h): hand-computed cases, its parts, symmetry and the
// optimal (not greedy) assignment.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "engine/simulation/ospa.h"

using namespace unisat;
using Catch::Matchers::WithinAbs;

TEST_CASE("ospa: two empty sets are 0 apart, one point against none is the cut-off", "[ospa]") {
  const Ospa none = ospa({}, {}, 100.0, 1.0);
  CHECK(none.distance == 0.0);
  CHECK(none.localisation == 0.0);
  CHECK(none.cardinality == 0.0);
  for (double p : {1.0, 2.0}) {
    const Ospa miss = ospa({Vec2(5, 5)}, {}, 100.0, p);
    CHECK_THAT(miss.distance, WithinAbs(100.0, 1e-12));
    CHECK(miss.localisation == 0.0);
    CHECK_THAT(miss.cardinality, WithinAbs(100.0, 1e-12));
    CHECK_THAT(ospa({}, {Vec2(5, 5)}, 100.0, p).distance, WithinAbs(100.0, 1e-12));
  }
}

TEST_CASE("ospa: one point each is their distance, cut at c", "[ospa]") {
  CHECK_THAT(ospa({Vec2(0, 0)}, {Vec2(3, 4)}, 100.0, 1.0).distance, WithinAbs(5.0, 1e-12));
  CHECK_THAT(ospa({Vec2(0, 0)}, {Vec2(3, 4)}, 100.0, 2.0).distance, WithinAbs(5.0, 1e-12));
  const Ospa far = ospa({Vec2(0, 0)}, {Vec2(300, 400)}, 100.0, 1.0);
  CHECK_THAT(far.distance, WithinAbs(100.0, 1e-12));
  CHECK_THAT(far.localisation, WithinAbs(100.0, 1e-12));
  CHECK(far.cardinality == 0.0);
}

TEST_CASE("ospa: a missing estimate costs c over the larger set, and the parts add up to OSPA^p",
          "[ospa]") {
  // Two objects, one estimate 1 m from the first: (1 + 100) / 2.
  const std::vector<Vec2> truth{Vec2(0, 0), Vec2(10, 0)};
  const Ospa o = ospa(truth, {Vec2(1, 0)}, 100.0, 1.0);
  CHECK_THAT(o.distance, WithinAbs(50.5, 1e-12));
  CHECK_THAT(o.localisation, WithinAbs(0.5, 1e-12));
  CHECK_THAT(o.cardinality, WithinAbs(50.0, 1e-12));
  // p = 2: ((1 + 100^2) / 2)^(1/2), and localisation^2 + cardinality^2 = OSPA^2.
  const Ospa o2 = ospa(truth, {Vec2(1, 0)}, 100.0, 2.0);
  CHECK_THAT(o2.distance, WithinAbs(std::sqrt((1.0 + 1e4) / 2.0), 1e-9));
  CHECK_THAT(o2.localisation * o2.localisation + o2.cardinality * o2.cardinality,
             WithinAbs(o2.distance * o2.distance, 1e-9));
}

TEST_CASE("ospa: the assignment is the optimal one, and the sets may be swapped", "[ospa]") {
  // Nearest-first would pair (3,0)-(2,0) and (0,0)-(6,0): 1 + 6. The optimum is 2 + 3.
  const std::vector<Vec2> truth{Vec2(0, 0), Vec2(3, 0)};
  const std::vector<Vec2> est{Vec2(2, 0), Vec2(6, 0)};
  CHECK_THAT(ospa(truth, est, 100.0, 1.0).distance, WithinAbs(2.5, 1e-12));
  const std::vector<Vec2> a{Vec2(0, 0), Vec2(40, 10), Vec2(-70, 3)};
  const std::vector<Vec2> b{Vec2(1, 2), Vec2(500, 0)};
  for (double p : {1.0, 2.0, 3.0})
    CHECK(ospa(a, b, 100.0, p).distance == ospa(b, a, 100.0, p).distance);
}
