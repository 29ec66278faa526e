#include "engine/simulation/monte_carlo.h"

#include <algorithm>
#include <cmath>

namespace unisat {

double t_quantile_975(int dof) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return 0.0;
  if (dof <= 30) return table[dof - 1];
  if (dof <= 60) return 2.042 + (2.000 - 2.042) * (dof - 30) / 30.0;
  if (dof <= 120) return 2.000 + (1.980 - 2.000) * (dof - 60) / 60.0;
  return 1.960;
}

namespace {

int rank_of(const std::vector<std::string>& order, const std::string& s) {
  const auto it = std::find(order.begin(), order.end(), s);
  return it == order.end() ? static_cast<int>(order.size()) : static_cast<int>(it - order.begin());
}

void mean_ci(const std::vector<double>& x, double& mean, double& ci) {
  const auto n = static_cast<double>(x.size());
  mean = 0.0;
  for (double v : x) mean += v;
  mean /= n;
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double sd = x.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  ci = t_quantile_975(static_cast<int>(x.size()) - 1) * sd / std::sqrt(n);
}

}  // namespace

std::vector<Aggregate> aggregate_runs(std::vector<RunResult> runs, const std::vector<std::string>& scenario_order,
                                      const std::vector<std::string>& planner_order) {
  std::sort(runs.begin(), runs.end(), [&](const RunResult& a, const RunResult& b) {
    const int sa = rank_of(scenario_order, a.scenario), sb = rank_of(scenario_order, b.scenario);
    if (sa != sb) return sa < sb;
    if (a.scenario != b.scenario) return a.scenario < b.scenario;
    const int pa = rank_of(planner_order, a.planner), pb = rank_of(planner_order, b.planner);
    if (pa != pb) return pa < pb;
    if (a.planner != b.planner) return a.planner < b.planner;
    return a.run < b.run;
  });
  std::vector<Aggregate> out;
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    while (j < runs.size() && runs[j].scenario == runs[i].scenario && runs[j].planner == runs[i].planner) ++j;
    Aggregate a;
    a.scenario = runs[i].scenario;
    a.planner = runs[i].planner;
    a.runs = static_cast<int>(j - i);
    std::vector<double> finals, all, found_t, found, truth, stay, t90, t95, t95_censored, p_final;
    std::size_t T = 0;
    for (std::size_t k = i; k < j; ++k) {
      finals.push_back(runs[k].ospa2_final);
      all.push_back(runs[k].ospa2_all_final);
      found_t.push_back(runs[k].ospa2_found_final);
      found.push_back(runs[k].found);
      truth.push_back(runs[k].truth);
      stay.push_back(runs[k].stay_fraction);
      if (runs[k].t_all_found_90 >= 0) t90.push_back(runs[k].t_all_found_90);
      if (runs[k].t_all_found_95 >= 0) t95.push_back(runs[k].t_all_found_95);
      t95_censored.push_back(runs[k].t_all_found_95 >= 0 ? runs[k].t_all_found_95
                                                          : static_cast<double>(runs[k].ospa2_curve.size()));
      p_final.push_back(runs[k].p_all_found_final);
      T = std::max(T, runs[k].ospa2_curve.size());
    }
    mean_ci(finals, a.ospa2_final_mean, a.ospa2_final_ci95);
    mean_ci(all, a.ospa2_all_final_mean, a.ospa2_all_final_ci95);
    mean_ci(found_t, a.ospa2_found_final_mean, a.ospa2_found_final_ci95);
    double unused = 0.0;
    mean_ci(found, a.found_mean, unused);
    mean_ci(truth, a.truth_mean, unused);
    mean_ci(stay, a.stay_fraction_mean, unused);
    a.reached_90 = static_cast<int>(t90.size());
    a.reached_95 = static_cast<int>(t95.size());
    if (!t90.empty()) mean_ci(t90, a.t_all_found_90_mean, unused);
    if (!t95.empty()) mean_ci(t95, a.t_all_found_95_mean, unused);
    mean_ci(t95_censored, a.t_all_found_95_censored_mean, a.t_all_found_95_censored_ci95);
    mean_ci(p_final, a.p_all_found_final_mean, a.p_all_found_final_ci95);
    for (std::size_t t = 0; t < T; ++t) {
      std::vector<double> col;
      for (std::size_t k = i; k < j; ++k)
        if (t < runs[k].ospa2_curve.size()) col.push_back(runs[k].ospa2_curve[t]);
      double m = 0, c = 0;
      mean_ci(col, m, c);
      a.ospa2_curve_mean.push_back(m);
      a.ospa2_curve_ci95.push_back(c);
    }
    out.push_back(std::move(a));
    i = j;
  }
  return out;
}

}  // namespace unisat
