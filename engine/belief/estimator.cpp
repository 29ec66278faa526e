#include "engine/belief/estimator.h"

#include <algorithm>

#include "engine/core/log_math.h"

namespace unisat {

int map_cardinality(const std::vector<double>& pmf) {
  int best = 0;
  for (std::size_t n = 1; n < pmf.size(); ++n)
    if (pmf[n] > pmf[static_cast<std::size_t>(best)]) best = static_cast<int>(n);
  return best;
}

namespace {

void add_tracks(const Glmb& g, const Hypothesis& h, const Lmb& lmb, std::vector<Estimate>& out) {
  for (int t : h.tracks) {
    const Track& tr = g.tracks[static_cast<std::size_t>(t)];
    Estimate e;
    e.label = tr.label;
    e.kind = tr.kind();
    e.moments = tr.moments();
    auto it = std::lower_bound(lmb.components.begin(), lmb.components.end(), tr.label,
                               [](const LmbComponent& c, const Label& l) { return c.label < l; });
    if (it != lmb.components.end() && it->label == tr.label) e.r = it->r;
    out.push_back(e);
  }
}

void sort_by_label(std::vector<Estimate>& e) {
  std::stable_sort(e.begin(), e.end(), [](const Estimate& a, const Estimate& b) { return a.label < b.label; });
}

}  // namespace

std::vector<Estimate> estimate(const Glmb& g, const Lmb& lmb) {
  std::vector<Estimate> out;
  if (g.hyps.empty()) return out;
  const int n_star = map_cardinality(g.cardinality());
  const Hypothesis* best = nullptr;
  for (const auto& h : g.hyps)
    if (static_cast<int>(h.tracks.size()) == n_star && (!best || h.log_w > best->log_w)) best = &h;
  if (!best) return out;
  add_tracks(g, *best, lmb, out);
  sort_by_label(out);
  return out;
}

std::vector<Estimate> estimate(const FactoredGlmb& g, const Lmb& lmb) {
  std::vector<Estimate> out;
  for (const auto& f : g.factors)
    if (f.hyps.empty()) return out;
  const int n_star = map_cardinality(g.cardinality());
  // best[f][n]: the heaviest hypothesis of factor f with n tracks (the first on ties).
  const std::size_t F = g.factors.size();
  std::vector<std::vector<int>> best(F);
  for (std::size_t f = 0; f < F; ++f) {
    const auto& hyps = g.factors[f].hyps;
    for (std::size_t i = 0; i < hyps.size(); ++i) {
      const std::size_t n = hyps[i].tracks.size();
      if (best[f].size() <= n) best[f].resize(n + 1, -1);
      int& b = best[f][n];
      if (b < 0 || hyps[i].log_w > hyps[static_cast<std::size_t>(b)].log_w) b = static_cast<int>(i);
    }
  }
  // dp[f][n]: the largest log-weight of one hypothesis per factor 0..f-1 with n tracks in all;
  // choice[f][n]: the size taken from factor f - 1 there. Sizes above n* are never needed.
  const auto N = static_cast<std::size_t>(n_star);
  std::vector<std::vector<double>> dp(F + 1, std::vector<double>(N + 1, kNegInf));
  std::vector<std::vector<int>> choice(F + 1, std::vector<int>(N + 1, -1));
  dp[0][0] = 0.0;
  for (std::size_t f = 0; f < F; ++f) {
    const auto& hyps = g.factors[f].hyps;
    for (std::size_t n = 0; n <= N; ++n) {
      if (dp[f][n] == kNegInf) continue;
      for (std::size_t k = 0; k < best[f].size() && n + k <= N; ++k) {
        if (best[f][k] < 0) continue;
        const double v = dp[f][n] + hyps[static_cast<std::size_t>(best[f][k])].log_w;
        if (v > dp[f + 1][n + k]) {
          dp[f + 1][n + k] = v;
          choice[f + 1][n + k] = static_cast<int>(k);
        }
      }
    }
  }
  if (dp[F][N] == kNegInf) return out;
  std::size_t n = N;
  for (std::size_t f = F; f-- > 0;) {
    const auto k = static_cast<std::size_t>(choice[f + 1][n]);
    const Glmb& fac = g.factors[f];
    add_tracks(fac, fac.hyps[static_cast<std::size_t>(best[f][k])], lmb, out);
    n -= k;
  }
  sort_by_label(out);
  return out;
}

}  // namespace unisat
