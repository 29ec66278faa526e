// Small helpers of the server benchmarks: reading /metrics and percentiles.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace unisat::bench {

/// The value of an unlabelled metric line "NAME VALUE" in a /metrics text, -1 when absent.
inline double metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
}

/// The p-quantile (0..1) of `v` by rank, 0 when empty.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

/// A Prometheus histogram NAME's cumulative buckets in a /metrics text: (upper bound, count)
/// in order, +Inf last as a bound of -1.
inline std::vector<std::pair<double, double>> histogram(const std::string& text, const std::string& name) {
  std::vector<std::pair<double, double>> out;
  const std::string key = name + "_bucket{le=\"";
  for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const auto b = at + key.size();
    const auto q = text.find('"', b);
    const std::string le = text.substr(b, q - b);
    const double count = std::stod(text.substr(text.find(' ', q) + 1));
    out.push_back({le == "+Inf" ? -1.0 : std::stod(le), count});
  }
  return out;
}

/// The p-quantile of the observations between two readings of one histogram (`to` minus
/// `from`), interpolated linearly inside its bucket as Prometheus' histogram_quantile does;
/// in the +Inf bucket, the largest finite bound.
inline double histogram_quantile(const std::vector<std::pair<double, double>>& from,
                                 const std::vector<std::pair<double, double>>& to, double p) {
  if (to.empty() || from.size() != to.size()) return 0.0;
  const double total = to.back().second - from.back().second;
  if (total <= 0) return 0.0;
  const double rank = p * total;
  double prev_count = 0, prev_bound = 0;
  for (std::size_t i = 0; i < to.size(); ++i) {
    const double count = to[i].second - from[i].second;
    if (count >= rank) {
      if (to[i].first < 0) return prev_bound;
      const double in_bucket = count - prev_count;
      return prev_bound + (to[i].first - prev_bound) * (in_bucket > 0 ? (rank - prev_count) / in_bucket : 1.0);
    }
    prev_count = count;
    if (to[i].first >= 0) prev_bound = to[i].first;
  }
  return prev_bound;
}

}  // namespace unisat::bench
