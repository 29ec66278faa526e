#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/core/assignment.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// All finite-cost injective row->column maps, costs summed in row order.
void enumerate(const Eigen::MatrixXd& c, int row, std::vector<bool>& used, double acc,
               std::vector<double>& out) {
  if (row == c.rows()) {
    out.push_back(acc);
    return;
  }
  for (int j = 0; j < c.cols(); ++j) {
    if (used[j] || c(row, j) == kInf) continue;
    used[j] = true;
    enumerate(c, row + 1, used, acc + c(row, j), out);
    used[j] = false;
  }
}

std::vector<double> brute_force_costs(const Eigen::MatrixXd& c) {
  std::vector<double> out;
  if (c.rows() > c.cols()) return out;
  std::vector<bool> used(static_cast<std::size_t>(c.cols()), false);
  enumerate(c, 0, used, 0.0, out);
  std::sort(out.begin(), out.end());
  return out;
}

// Exact optimum by dynamic programming over column subsets (cols <= 16).
double subset_dp_optimum(const Eigen::MatrixXd& c) {
  const int n = static_cast<int>(c.rows());
  const int m = static_cast<int>(c.cols());
  std::vector<double> dp(std::size_t{1} << m, kInf);
  dp[0] = 0.0;
  double best = kInf;
  for (unsigned mask = 0; mask < (1u << m); ++mask) {
    if (dp[mask] == kInf) continue;
    const int row = __builtin_popcount(mask);
    if (row == n) {
      best = std::min(best, dp[mask]);
      continue;
    }
    for (int j = 0; j < m; ++j) {
      if ((mask >> j) & 1u) continue;
      if (c(row, j) == kInf) continue;
      const unsigned next = mask | (1u << j);
      dp[next] = std::min(dp[next], dp[mask] + c(row, j));
    }
  }
  return best;
}

void check_valid(const Eigen::MatrixXd& c, const unisat::Assignment& a) {
  REQUIRE(static_cast<int>(a.col_of_row.size()) == c.rows());
  std::vector<bool> used(static_cast<std::size_t>(c.cols()), false);
  double sum = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = a.col_of_row[i];
    REQUIRE(j >= 0);
    REQUIRE(j < c.cols());
    REQUIRE_FALSE(used[j]);
    used[j] = true;
    REQUIRE(c(i, j) != kInf);
    sum += c(i, j);
  }
  REQUIRE(a.cost == Approx(sum).margin(1e-12));
}

// Random matrix: entries +inf with probability p_inf, otherwise uniform reals in [-10, 10]
// or (integer_costs) small integers in [-3, 3] to create many ties.
Eigen::MatrixXd random_matrix(std::mt19937& rng, int n, int m, double p_inf, bool integer_costs) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> real(-10.0, 10.0);
  std::uniform_int_distribution<int> small(-3, 3);
  Eigen::MatrixXd c(n, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      if (unit(rng) < p_inf) {
        c(i, j) = kInf;
      } else {
        c(i, j) = integer_costs ? static_cast<double>(small(rng)) : real(rng);
      }
    }
  }
  return c;
}

}  // namespace

TEST_CASE("solve_assignment: hand-checked square matrix", "[assignment]") {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  // Permutation costs: 6, 11, 5, 9, 7, 6 -> optimum 5 with rows -> (1, 0, 2).
  const auto a = unisat::solve_assignment(c);
  REQUIRE(a.has_value());
  CHECK(a->cost == Approx(5.0));
  CHECK(a->col_of_row == std::vector<int>{1, 0, 2});
}

TEST_CASE("solve_assignment: hand-checked rectangular matrix", "[assignment]") {
  Eigen::MatrixXd c(2, 3);
  c << 1, 2, 3,  //
      2, 4, 6;
  // Options: 5, 7, 4, 8, 5, 7 -> optimum 4 with row 0 -> 1, row 1 -> 0.
  const auto a = unisat::solve_assignment(c);
  REQUIRE(a.has_value());
  CHECK(a->cost == Approx(4.0));
  CHECK(a->col_of_row == std::vector<int>{1, 0});
}

TEST_CASE("solve_assignment: negative costs", "[assignment]") {
  Eigen::MatrixXd c(2, 2);
  c << -5, -1,  //
      -2, -10;
  const auto a = unisat::solve_assignment(c);
  REQUIRE(a.has_value());
  CHECK(a->cost == Approx(-15.0));
  CHECK(a->col_of_row == std::vector<int>{0, 1});
}

TEST_CASE("solve_assignment: forbidden entries steer the solution", "[assignment]") {
  Eigen::MatrixXd c(3, 4);
  c << 1, kInf, kInf, 100,  //
      1, 2, kInf, kInf,     //
      kInf, 1, 5, kInf;
  // Row 1 can only use 0 or 1. Best: r0->3 (100) is bad; r0->0, r1->1, r2->2: 1+2+5 = 8.
  // Alternative: r0->3, r1->0, r2->1: 100+1+1 = 102. Optimum 8.
  const auto a = unisat::solve_assignment(c);
  REQUIRE(a.has_value());
  CHECK(a->cost == Approx(8.0));
  CHECK(a->col_of_row == std::vector<int>{0, 1, 2});
}

TEST_CASE("solve_assignment: degenerate shapes and infeasibility", "[assignment]") {
  SECTION("0 x 0 gives one empty assignment") {
    const auto a = unisat::solve_assignment(Eigen::MatrixXd(0, 0));
    REQUIRE(a.has_value());
    CHECK(a->col_of_row.empty());
    CHECK(a->cost == 0.0);
  }
  SECTION("0 rows, some columns gives one empty assignment") {
    const auto a = unisat::solve_assignment(Eigen::MatrixXd(0, 5));
    REQUIRE(a.has_value());
    CHECK(a->col_of_row.empty());
    CHECK(a->cost == 0.0);
  }
  SECTION("rows but no columns is infeasible") {
    CHECK_FALSE(unisat::solve_assignment(Eigen::MatrixXd(2, 0)).has_value());
  }
  SECTION("more rows than columns is infeasible") {
    CHECK_FALSE(unisat::solve_assignment(Eigen::MatrixXd::Zero(3, 2)).has_value());
  }
  SECTION("a row of +inf is infeasible") {
    Eigen::MatrixXd c(2, 3);
    c << 1, 2, 3,  //
        kInf, kInf, kInf;
    CHECK_FALSE(unisat::solve_assignment(c).has_value());
  }
  SECTION("two rows sharing a single allowed column is infeasible") {
    Eigen::MatrixXd c(2, 3);
    c << kInf, 1, kInf,  //
        kInf, 2, kInf;
    CHECK_FALSE(unisat::solve_assignment(c).has_value());
  }
  SECTION("1 x 1") {
    Eigen::MatrixXd c(1, 1);
    c << -3.5;
    const auto a = unisat::solve_assignment(c);
    REQUIRE(a.has_value());
    CHECK(a->cost == -3.5);
    CHECK(a->col_of_row == std::vector<int>{0});
    c << kInf;
    CHECK_FALSE(unisat::solve_assignment(c).has_value());
  }
}

TEST_CASE("solve_assignment: random matrices vs brute force", "[assignment][random]") {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> rows_dist(0, 6);
  const double p_infs[] = {0.0, 0.2, 0.5, 0.8};
  int feasible = 0;
  int infeasible = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = rows_dist(rng);
    const int m = std::uniform_int_distribution<int>(n, 9)(rng);
    const double p_inf = p_infs[trial % 4];
    const bool integer_costs = (trial / 4) % 2 == 1;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, p_inf, integer_costs);
    const std::vector<double> all = brute_force_costs(c);
    const auto a = unisat::solve_assignment(c);
    INFO("trial " << trial << " n=" << n << " m=" << m);
    if (all.empty()) {
      ++infeasible;
      CHECK_FALSE(a.has_value());
    } else {
      ++feasible;
      REQUIRE(a.has_value());
      check_valid(c, *a);
      CHECK(a->cost == Approx(all.front()).margin(1e-9));
    }
  }
  // The generator must exercise both outcomes.
  CHECK(feasible > 1000);
  CHECK(infeasible > 200);
}

TEST_CASE("solve_assignment: larger random matrices vs subset DP", "[assignment][random]") {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = std::uniform_int_distribution<int>(1, 12)(rng);
    const int m = std::uniform_int_distribution<int>(n, 16)(rng);
    const double p_inf = (trial % 3) * 0.25;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, p_inf, trial % 2 == 0);
    const double best = subset_dp_optimum(c);
    const auto a = unisat::solve_assignment(c);
    INFO("trial " << trial << " n=" << n << " m=" << m);
    if (best == kInf) {
      CHECK_FALSE(a.has_value());
    } else {
      REQUIRE(a.has_value());
      check_valid(c, *a);
      CHECK(a->cost == Approx(best).margin(1e-9));
    }
  }
}

TEST_CASE("solve_assignment: GLMB-sized problem is valid and deterministic", "[assignment]") {
  std::mt19937 rng(2024);
  const Eigen::MatrixXd c = random_matrix(rng, 30, 70, 0.3, false);
  const auto a = unisat::solve_assignment(c);
  const auto b = unisat::solve_assignment(c);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  check_valid(c, *a);
  CHECK(a->col_of_row == b->col_of_row);
  CHECK(a->cost == b->cost);
  // Local optimality: no improving swap of two rows' columns or move to an unused column.
  std::vector<bool> used(70, false);
  for (int j : a->col_of_row) used[j] = true;
  for (int i = 0; i < 30; ++i) {
    const int ji = a->col_of_row[i];
    for (int j = 0; j < 70; ++j) {
      if (!used[j]) CHECK(c(i, j) >= c(i, ji) - 1e-9);
    }
    for (int k = i + 1; k < 30; ++k) {
      const int jk = a->col_of_row[k];
      CHECK(c(i, jk) + c(k, ji) >= c(i, ji) + c(k, jk) - 1e-9);
    }
  }
}
