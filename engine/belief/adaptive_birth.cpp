#include "engine/belief/adaptive_birth.h"

#include <algorithm>

namespace unisat {

std::vector<double> birth_existence(const BirthParams& p, const std::vector<double>& unexplained) {
  double total = 0.0;
  for (double u : unexplained) total += std::clamp(u, 0.0, 1.0);
  // Per measurement: r_b each. Spread: r_b each while the scan's births expect at most
  // lambda_b objects, lambda_b / sum u beyond.
  const double scale = p.rule == BirthRule::PerMeasurement || total * p.r_b <= p.lambda_b
                           ? p.r_b
                           : p.lambda_b / total;
  std::vector<double> r(unexplained.size());
  for (std::size_t j = 0; j < r.size(); ++j) r[j] = scale * std::clamp(unexplained[j], 0.0, 1.0);
  return r;
}

}  // namespace unisat
