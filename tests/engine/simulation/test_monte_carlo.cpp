// The study's aggregation (engine/simulation/monte_carlo): means, 95% margins, the censored
// time until everyone is found and the final P(all found), against figures worked by hand.
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/simulation/monte_carlo.h"

using namespace unisat;

namespace {

RunResult run(const std::string& scenario, int k, double ospa, int t95, double p_final, int steps) {
  RunResult r;
  r.scenario = scenario;
  r.planner = "unisat";
  r.run = k;
  r.seed = static_cast<std::uint64_t>(k + 1);
  r.ospa2_final = r.ospa2_all_final = r.ospa2_found_final = ospa;
  r.t_all_found_95 = t95;
  r.t_all_found_90 = t95;
  r.p_all_found_final = p_final;
  r.ospa2_curve.assign(static_cast<std::size_t>(steps), ospa);
  return r;
}

}  // namespace

TEST_CASE("Student's t quantile is the table's at small samples and 1.96 at large ones", "[monte_carlo]") {
  CHECK(t_quantile_975(1) == 12.706);
  CHECK(t_quantile_975(2) == 4.303);
  CHECK(t_quantile_975(99) == Approx(1.987).margin(1e-3));
  CHECK(t_quantile_975(1000) == 1.96);
  CHECK(t_quantile_975(0) == 0.0);
}

TEST_CASE("aggregates give means and 95% margins per scenario, in the order asked", "[monte_carlo]") {
  // Three runs of "b" (given first), two of "a"; shuffled on input.
  std::vector<RunResult> runs{run("a", 1, 30.0, -1, 0.2, 500), run("b", 2, 14.0, 100, 0.99, 500),
                              run("b", 0, 10.0, 300, 0.96, 500), run("a", 0, 20.0, 400, 0.95, 500),
                              run("b", 1, 12.0, -1, 0.50, 500)};
  const auto aggs = aggregate_runs(runs, {"b", "a"}, {"unisat"});
  REQUIRE(aggs.size() == 2);
  const Aggregate& b = aggs[0];
  CHECK(b.scenario == "b");
  CHECK(b.runs == 3);
  // 10, 12, 14: mean 12, sd 2, margin 4.303 * 2 / sqrt(3).
  CHECK(b.ospa2_final_mean == Approx(12.0));
  CHECK(b.ospa2_final_ci95 == Approx(4.303 * 2.0 / std::sqrt(3.0)));
  // Reached 0.95 in two of three (300, 100); the third censored at its 500 steps.
  CHECK(b.reached_95 == 2);
  CHECK(b.t_all_found_95_mean == Approx(200.0));
  CHECK(b.t_all_found_95_censored_mean == Approx(300.0));
  CHECK(b.t_all_found_95_censored_ci95 == Approx(4.303 * 200.0 / std::sqrt(3.0)));
  // P(all found) at the end: 0.96, 0.50, 0.99, whether or not the run reached a bound.
  const double m = (0.96 + 0.50 + 0.99) / 3.0;
  const double sd = std::sqrt(((0.96 - m) * (0.96 - m) + (0.50 - m) * (0.50 - m) + (0.99 - m) * (0.99 - m)) / 2.0);
  CHECK(b.p_all_found_final_mean == Approx(m));
  CHECK(b.p_all_found_final_ci95 == Approx(4.303 * sd / std::sqrt(3.0)));

  const Aggregate& a = aggs[1];
  CHECK(a.scenario == "a");
  CHECK(a.runs == 2);
  CHECK(a.ospa2_final_mean == Approx(25.0));
  CHECK(a.ospa2_final_ci95 == Approx(12.706 * std::sqrt(50.0) / std::sqrt(2.0)));
  CHECK(a.reached_95 == 1);
  CHECK(a.t_all_found_95_censored_mean == Approx(450.0));
  CHECK(a.p_all_found_final_mean == Approx(0.575));
  CHECK(a.ospa2_curve_mean.size() == 500);
  CHECK(a.ospa2_curve_mean.front() == Approx(25.0));
}

TEST_CASE("aggregates do not depend on the order the runs come in", "[monte_carlo]") {
  std::vector<RunResult> runs;
  for (int k = 0; k < 7; ++k) runs.push_back(run("s", k, 10.0 + 1.7 * k, k % 2 ? -1 : 50 * k, 0.1 * k, 20));
  const auto one = aggregate_runs(runs, {"s"}, {"unisat"});
  std::reverse(runs.begin(), runs.end());
  const auto two = aggregate_runs(runs, {"s"}, {"unisat"});
  REQUIRE(one.size() == 1);
  REQUIRE(two.size() == 1);
  CHECK(one[0].ospa2_final_mean == two[0].ospa2_final_mean);
  CHECK(one[0].ospa2_final_ci95 == two[0].ospa2_final_ci95);
  CHECK(one[0].p_all_found_final_mean == two[0].p_all_found_final_mean);
  CHECK(one[0].p_all_found_final_ci95 == two[0].p_all_found_final_ci95);
  CHECK(one[0].t_all_found_95_censored_mean == two[0].t_all_found_95_censored_mean);
}
