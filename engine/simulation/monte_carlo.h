// Monte Carlo study bookkeeping: per-run results and their aggregation per
// (scenario, planner): mean final OSPA(2) with its 95% confidence margin and the mean curve.
// Aggregation sorts the runs first, so shards merged in any order give the same figures,
// bit for bit, as one run of the whole study.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace unisat {

struct RunResult {
  std::string scenario;
  std::string planner;
  int run = 0;
  std::uint64_t seed = 0;
  double ospa2_final = 0.0;  ///< of the study's --ospa-tracks
  double ospa2_mean = 0.0;
  double ospa2_all_final = 0.0;    ///< on every estimated track
  double ospa2_found_final = 0.0;  ///< on the found (GM) tracks
  int found = 0;                   ///< objects tracked (GM estimates) at the end
  int truth = 0;
  int plans = 0;
  double stay_fraction = 0.0;      ///< share of the plans that chose "stay"
  int t_all_found_90 = -1;         ///< first t with P(all found) >= 0.9; -1 never
  int t_all_found_95 = -1;         ///< the same for 0.95
  double p_all_found_final = 0.0;  ///< P(all found) after the last step
  double seconds = 0.0;  ///< wall time of the run (not part of the aggregates)
  std::vector<double> ospa2_curve;
};

struct Aggregate {
  std::string scenario;
  std::string planner;
  int runs = 0;
  double ospa2_final_mean = 0.0;
  double ospa2_final_ci95 = 0.0;  ///< half-width: t_{0.975, n-1} s / sqrt(n)
  double ospa2_all_final_mean = 0.0, ospa2_all_final_ci95 = 0.0;
  double ospa2_found_final_mean = 0.0, ospa2_found_final_ci95 = 0.0;
  double found_mean = 0.0;          ///< objects tracked at the end
  double truth_mean = 0.0;
  double stay_fraction_mean = 0.0;
  /// Time until P(all found) first reached 0.9 (0.95): the mean over the runs that reached
  /// it, and how many did (the others never did within T).
  double t_all_found_90_mean = 0.0, t_all_found_95_mean = 0.0;
  int reached_90 = 0, reached_95 = 0;
  /// Time until P(all found) first reached 0.95 over every run, a run that never did counted at
  /// its number of steps (censored at T: a lower bound of its time), with its 95% margin.
  double t_all_found_95_censored_mean = 0.0, t_all_found_95_censored_ci95 = 0.0;
  /// P(all found) after the last step, its mean over the runs and 95% margin.
  double p_all_found_final_mean = 0.0, p_all_found_final_ci95 = 0.0;
  std::vector<double> ospa2_curve_mean;
  std::vector<double> ospa2_curve_ci95;
};

/// Two-sided 97.5% quantile of Student's t with `dof` degrees of freedom.
double t_quantile_975(int dof);

/// One aggregate per (scenario, planner), in order of first appearance after sorting the runs
/// by (scenario order given, planner order given, run).
std::vector<Aggregate> aggregate_runs(std::vector<RunResult> runs, const std::vector<std::string>& scenario_order,
                                      const std::vector<std::string>& planner_order);

}  // namespace unisat
