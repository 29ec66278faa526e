// Log-domain arithmetic for hypothesis and particle weights (weights are kept as natural
// logarithms and normalised with log-sum-exp, so that products of many small likelihoods
// never underflow).
#pragma once

#include <cmath>
#include <limits>
#include <span>

namespace unisat {

inline constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// log(exp(a) + exp(b)), exact for -inf inputs.
inline double log_add(double a, double b) {
  if (a == kNegInf) return b;
  if (b == kNegInf) return a;
  return a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
}

/// log(sum_i exp(x_i)); -inf for an empty span or all -inf.
double log_sum_exp(std::span<const double> x);

/// log(x) with log(0) = -inf (no floating-point exception path for 0).
inline double safe_log(double x) { return x > 0.0 ? std::log(x) : kNegInf; }

}  // namespace unisat
