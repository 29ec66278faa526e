// Association maps of the joint prediction-update: Gibbs sampling and ranked assignment
// against brute-force enumeration.
#include <catch2/catch.hpp>

#include <algorithm>
#include <functional>
#include <set>

#include "engine/belief/association.h"
#include "engine/core/log_math.h"

using namespace unisat;

namespace {

AssociationProblem random_problem(int rows, int meas, Rng& rng) {
  AssociationProblem p;
  p.rows = rows;
  p.meas = meas;
  p.log_eta.resize(static_cast<std::size_t>(rows * p.cols()));
  for (int i = 0; i < rows; ++i)
    for (int c = 0; c < p.cols(); ++c) p.at(i, c) = rng.uniform() < 0.15 && c >= 2 ? kNegInf : 4 * rng.normal();
  return p;
}

/// Every feasible map, with its log-weight.
std::vector<std::pair<double, AssociationMap>> all_maps(const AssociationProblem& p) {
  std::vector<std::pair<double, AssociationMap>> out;
  AssociationMap g(static_cast<std::size_t>(p.rows));
  std::vector<bool> used(static_cast<std::size_t>(p.meas), false);
  std::function<void(int)> rec = [&](int i) {
    if (i == p.rows) {
      const double w = p.log_weight(g);
      if (w > kNegInf) out.emplace_back(w, g);
      return;
    }
    for (int o = -1; o <= p.meas; ++o) {
      if (o > 0 && used[static_cast<std::size_t>(o - 1)]) continue;
      if (o > 0) used[static_cast<std::size_t>(o - 1)] = true;
      g[static_cast<std::size_t>(i)] = o;
      rec(i + 1);
      if (o > 0) used[static_cast<std::size_t>(o - 1)] = false;
    }
  };
  rec(0);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return out;
}

}  // namespace

TEST_CASE("Murty association returns the k best maps in order", "[association]") {
  Rng rng(12);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 1 + static_cast<int>(rng.below(4)), meas = static_cast<int>(rng.below(4));
    const auto p = random_problem(rows, meas, rng);
    const auto all = all_maps(p);
    const int k = 1 + static_cast<int>(rng.below(12));
    const auto got = murty_associations(p, k);
    REQUIRE(got.size() == std::min<std::size_t>(all.size(), static_cast<std::size_t>(k)));
    for (std::size_t i = 0; i < got.size(); ++i)
      CHECK(p.log_weight(got[i]) == Approx(all[i].first).margin(1e-9));
  }
}

TEST_CASE("Gibbs association visits valid, distinct maps including the best ones", "[association]") {
  Rng rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 1 + static_cast<int>(rng.below(4)), meas = static_cast<int>(rng.below(4));
    const auto p = random_problem(rows, meas, rng);
    const auto all = all_maps(p);
    const auto got = gibbs_associations(p, 2000, rng);
    std::set<AssociationMap> distinct(got.begin(), got.end());
    CHECK(distinct.size() == got.size());
    for (const auto& g : got) {
      CHECK(p.log_weight(g) > kNegInf);
      std::set<int> seen;
      for (int o : g)
        if (o > 0) CHECK(seen.insert(o).second);  // a measurement at most once
    }
    // With 2000 sweeps on these small problems, every map holding more than 1% of the
    // mass is visited.
    std::vector<double> lw;
    for (const auto& a : all) lw.push_back(a.first);
    const double lz = log_sum_exp(lw);
    for (const auto& a : all)
      if (a.first - lz > std::log(0.01)) CHECK(distinct.count(a.second) == 1);
  }
}

TEST_CASE("Gibbs association is deterministic for a seed", "[association]") {
  Rng r0(5);
  const auto p = random_problem(5, 4, r0);
  Rng a(77), b(77);
  CHECK(gibbs_associations(p, 300, a) == gibbs_associations(p, 300, b));
}

TEST_CASE("a small problem's maps are enumerated exactly, and only when few enough", "[association]") {
  Rng rng(31);
  for (int trial = 0; trial < 60; ++trial) {
    const int rows = static_cast<int>(rng.below(5)), meas = static_cast<int>(rng.below(4));
    AssociationProblem p = random_problem(rows, meas, rng);
    if (rows > 0 && rng.uniform() < 0.2) p.at(0, 0) = kNegInf;  // a row that cannot die
    auto brute = all_maps(p);
    std::set<AssociationMap> expect;
    for (const auto& [w, g] : brute) expect.insert(g);
    const auto got = all_associations(p, 1e9);
    REQUIRE(got.has_value());
    CHECK(std::set<AssociationMap>(got->begin(), got->end()) == expect);
    CHECK(std::is_sorted(got->begin(), got->end()));
    CHECK(got->size() == expect.size());  // no duplicates
    // The bound is the product of the rows' options: with a limit below it, nothing.
    double bound = 1.0;
    for (int i = 0; i < rows; ++i) {
      int o = 0;
      for (int c = 0; c < p.cols(); ++c) o += p.at(i, c) > kNegInf ? 1 : 0;
      bound *= o;
    }
    if (bound >= 2) CHECK(!all_associations(p, bound - 1).has_value());
    CHECK(all_associations(p, bound).has_value());
  }
}
