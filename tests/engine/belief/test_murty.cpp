#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "engine/belief/murty.h"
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

// Every assignment valid (distinct in-range finite columns, cost == sum), assignments pairwise
// distinct, costs non-decreasing.
void check_ranked_list(const Eigen::MatrixXd& c, const std::vector<unisat::Assignment>& list) {
  std::set<std::vector<int>> seen;
  for (std::size_t t = 0; t < list.size(); ++t) {
    const auto& a = list[t];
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
    REQUIRE(seen.insert(a.col_of_row).second);
    if (t > 0) REQUIRE(list[t - 1].cost <= a.cost);
  }
}

std::vector<double> costs_of(const std::vector<unisat::Assignment>& list) {
  std::vector<double> out;
  for (const auto& a : list) out.push_back(a.cost);
  return out;
}

void check_costs_match(const std::vector<double>& got, const std::vector<double>& want) {
  REQUIRE(got.size() == want.size());
  for (std::size_t t = 0; t < got.size(); ++t) {
    INFO("rank " << t);
    REQUIRE(got[t] == Approx(want[t]).margin(1e-9));
  }
}

}  // namespace

TEST_CASE("murty: hand-checked full ranking of a 3x3 matrix", "[murty]") {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  // Permutation costs: (0,1,2)=6 (0,2,1)=11 (1,0,2)=5 (1,2,0)=9 (2,0,1)=7 (2,1,0)=6.
  const auto list = unisat::murty_k_best(c, 10);
  check_ranked_list(c, list);
  check_costs_match(costs_of(list), {5, 6, 6, 7, 9, 11});
  CHECK(list.front().col_of_row == std::vector<int>{1, 0, 2});
  CHECK(list[3].col_of_row == std::vector<int>{2, 0, 1});
  CHECK(list[4].col_of_row == std::vector<int>{1, 2, 0});
  CHECK(list[5].col_of_row == std::vector<int>{0, 2, 1});
}

TEST_CASE("murty: hand-checked ranking of a rectangular matrix", "[murty]") {
  Eigen::MatrixXd c(2, 3);
  c << 1, 2, 3,  //
      2, 4, 6;
  // (0,1)=5 (0,2)=7 (1,0)=4 (1,2)=8 (2,0)=5 (2,1)=7.
  const auto list = unisat::murty_k_best(c, 6);
  check_ranked_list(c, list);
  check_costs_match(costs_of(list), {4, 5, 5, 7, 7, 8});
  CHECK(list.front().col_of_row == std::vector<int>{1, 0});
  CHECK(list.back().col_of_row == std::vector<int>{1, 2});
  // Prefix: asking for fewer gives the same leading costs.
  check_costs_match(costs_of(unisat::murty_k_best(c, 3)), {4, 5, 5});
}

TEST_CASE("murty: forbidden entries and negative costs", "[murty]") {
  Eigen::MatrixXd c(2, 3);
  c << -1, kInf, -4,  //
      kInf, -2, -3;
  // Feasible: (0,1)=-3, (0,2)=-4, (2,1)=-6. (2,2) invalid, others forbidden.
  const auto list = unisat::murty_k_best(c, 100);
  check_ranked_list(c, list);
  check_costs_match(costs_of(list), {-6, -4, -3});
  CHECK(list[0].col_of_row == std::vector<int>{2, 1});
  CHECK(list[1].col_of_row == std::vector<int>{0, 2});
  CHECK(list[2].col_of_row == std::vector<int>{0, 1});
}

TEST_CASE("murty: degenerate inputs", "[murty]") {
  Eigen::MatrixXd c(2, 2);
  c << 1, 2,  //
      3, 4;
  SECTION("k <= 0 gives nothing") {
    CHECK(unisat::murty_k_best(c, 0).empty());
    CHECK(unisat::murty_k_best(c, -3).empty());
  }
  SECTION("0 rows gives one empty assignment") {
    const auto list = unisat::murty_k_best(Eigen::MatrixXd(0, 4), 5);
    REQUIRE(list.size() == 1);
    CHECK(list[0].col_of_row.empty());
    CHECK(list[0].cost == 0.0);
    CHECK(unisat::murty_k_best(Eigen::MatrixXd(0, 0), 1).size() == 1);
  }
  SECTION("rows but no columns, or rows > cols, is infeasible") {
    CHECK(unisat::murty_k_best(Eigen::MatrixXd(2, 0), 3).empty());
    CHECK(unisat::murty_k_best(Eigen::MatrixXd::Zero(3, 2), 3).empty());
  }
  SECTION("a row of +inf is infeasible") {
    Eigen::MatrixXd d(2, 3);
    d << 1, 2, 3,  //
        kInf, kInf, kInf;
    CHECK(unisat::murty_k_best(d, 4).empty());
  }
  SECTION("single feasible assignment") {
    Eigen::MatrixXd d(2, 3);
    d << kInf, 7, kInf,  //
        kInf, kInf, 1;
    const auto list = unisat::murty_k_best(d, 4);
    REQUIRE(list.size() == 1);
    CHECK(list[0].col_of_row == std::vector<int>{1, 2});
    CHECK(list[0].cost == 8.0);
  }
  SECTION("k larger than the number of assignments") {
    const auto list = unisat::murty_k_best(c, 50);
    check_ranked_list(c, list);
    check_costs_match(costs_of(list), {5, 5});
    // "All of them" must not try to reserve k entries.
    check_costs_match(costs_of(unisat::murty_k_best(c, std::numeric_limits<int>::max())), {5, 5});
  }
  SECTION("1 x n") {
    Eigen::MatrixXd d(1, 4);
    d << 3, kInf, -1, 2;
    const auto list = unisat::murty_k_best(d, 10);
    check_ranked_list(d, list);
    check_costs_match(costs_of(list), {-1, 2, 3});
  }
}

TEST_CASE("murty: full ranking of random matrices vs brute force", "[murty][random]") {
  std::mt19937 rng(4242);
  const double p_infs[] = {0.0, 0.15, 0.4, 0.7};
  int nonempty = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const int n = std::uniform_int_distribution<int>(0, 5)(rng);
    const int m = std::uniform_int_distribution<int>(n, 7)(rng);
    const double p_inf = p_infs[trial % 4];
    const bool integer_costs = (trial / 4) % 2 == 1;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, p_inf, integer_costs);
    const std::vector<double> all = brute_force_costs(c);
    INFO("trial " << trial << " n=" << n << " m=" << m << " p_inf=" << p_inf);
    // k beyond the number of feasible assignments: the whole ranked list comes back.
    const int k = static_cast<int>(all.size()) + 3;
    const auto list = unisat::murty_k_best(c, k);
    check_ranked_list(c, list);
    check_costs_match(costs_of(list), all);
    if (!all.empty()) {
      ++nonempty;
      const auto best = unisat::solve_assignment(c);
      REQUIRE(best.has_value());
      CHECK(list.front().cost == Approx(best->cost).margin(1e-9));
    }
    // Truncated requests (half, and a few) give the leading part of the ranking; these
    // exercise the internal pruning of subproblems that cannot make the cut.
    for (const int k2 : {static_cast<int>(all.size()) / 2, 1 + trial % 5}) {
      if (k2 < 1 || k2 >= static_cast<int>(all.size())) continue;
      const auto part = unisat::murty_k_best(c, k2);
      check_ranked_list(c, part);
      check_costs_match(costs_of(part), std::vector<double>(all.begin(), all.begin() + k2));
    }
  }
  CHECK(nonempty > 1000);
}

TEST_CASE("murty: 6x9 random matrices vs brute force", "[murty][random]") {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 6;
    const int m = trial < 2 ? 6 : 9;
    const double p_inf = (trial % 4) * 0.2;
    const Eigen::MatrixXd c = random_matrix(rng, n, m, p_inf, trial % 2 == 1);
    const std::vector<double> all = brute_force_costs(c);
    INFO("trial " << trial << " m=" << m << " feasible=" << all.size());
    // The complete ranking for a few, the best 3000 for the rest (keeps the test fast).
    const int k = trial < 4 ? static_cast<int>(all.size()) + 1 : (trial % 2 == 0 ? 3000 : 25);
    const auto list = unisat::murty_k_best(c, k);
    check_ranked_list(c, list);
    const std::size_t want = std::min(all.size(), static_cast<std::size_t>(k));
    check_costs_match(costs_of(list), std::vector<double>(all.begin(), all.begin() + want));
  }
}

TEST_CASE("murty: deterministic output", "[murty]") {
  std::mt19937 rng(31337);
  for (int trial = 0; trial < 4; ++trial) {
    // Integer costs in [-3, 3] produce massive ties: the order must still be reproducible.
    const Eigen::MatrixXd c = random_matrix(rng, 20, 50, 0.3, trial % 2 == 0);
    const auto a = unisat::murty_k_best(c, 100);
    const auto b = unisat::murty_k_best(c, 100);
    REQUIRE(a.size() == 100);
    REQUIRE(a.size() == b.size());
    for (std::size_t t = 0; t < a.size(); ++t) {
      CHECK(a[t].col_of_row == b[t].col_of_row);
      CHECK(a[t].cost == b[t].cost);
    }
    check_ranked_list(c, a);
  }
}

TEST_CASE("murty: GLMB-sized problem", "[murty]") {
  std::mt19937 rng(8);
  const Eigen::MatrixXd c = random_matrix(rng, 30, 70, 0.5, false);
  const auto list = unisat::murty_k_best(c, 200);
  REQUIRE(list.size() == 200);
  check_ranked_list(c, list);
  const auto best = unisat::solve_assignment(c);
  REQUIRE(best.has_value());
  CHECK(list.front().cost == Approx(best->cost).margin(1e-9));
  // Prefix consistency with a smaller k.
  const auto head = unisat::murty_k_best(c, 20);
  REQUIRE(head.size() == 20);
  for (std::size_t t = 0; t < head.size(); ++t) {
    CHECK(head[t].cost == Approx(list[t].cost).margin(1e-9));
  }
}
