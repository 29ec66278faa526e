#include "engine/core/log_math.h"

#include <algorithm>

#include "engine/core/param_error.h"

namespace unisat {

double log_sum_exp(std::span<const double> x) {
  double m = kNegInf;
  for (double v : x) m = std::max(m, v);
  if (m == kNegInf) return kNegInf;
  double s = 0.0;
  for (double v : x) s += std::exp(v - m);
  return m + std::log(s);
}

bool is_finite(double x) { return std::isfinite(x); }

}  // namespace unisat
