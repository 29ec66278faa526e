#include "engine/simulation/ospa2.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "engine/core/assignment.h"

namespace unisat {
namespace {

/// The points of one track inside the window, sorted by t.
struct Span {
  const TrackPoint* begin = nullptr;
  const TrackPoint* end = nullptr;
};

/// d(x, y): the mean over the steps where x or y exists of min(c, ||x_k - y_k||), c where
/// only one exists. Both spans are non-empty, so the count is at least 1.
double base_distance(Span x, Span y, double c) {
  double sum = 0.0;
  long long steps = 0;
  const TrackPoint* a = x.begin;
  const TrackPoint* b = y.begin;
  while (a != x.end || b != y.end) {
    if (b == y.end || (a != x.end && a->t < b->t)) {
      sum += c;
      ++a;
    } else if (a == x.end || b->t < a->t) {
      sum += c;
      ++b;
    } else {
      sum += std::min(c, (a->pos_m - b->pos_m).norm());
      ++a;
      ++b;
    }
    ++steps;
  }
  assert(steps > 0);
  return sum / static_cast<double>(steps);
}

/// x^p, exact for p = 1.
double power(double x, double p) { return p == 1.0 ? x : std::pow(x, p); }

/// OSPA(2) of the tracks of one window (in the canonical order: by id). The single evaluation
/// path of ospa2_at, ospa2_curve and Ospa2Accumulator.
double ospa2_window(const std::vector<Span>& truth, const std::vector<Span>& est, const Ospa2Params& p) {
  const bool truth_rows = truth.size() <= est.size();
  const std::vector<Span>& rows = truth_rows ? truth : est;
  const std::vector<Span>& cols = truth_rows ? est : truth;
  const auto m = static_cast<Eigen::Index>(rows.size());
  const auto n = static_cast<Eigen::Index>(cols.size());
  if (n == 0) return 0.0;
  const double c = p.cutoff_m;

  // Costs (d / c)^p in [0, 1]: the c^p factor is taken out so that it cannot overflow.
  double total = 0.0;
  if (m > 0) {
    Eigen::MatrixXd cost(m, n);
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < n; ++j) {
        const double d = truth_rows ? base_distance(rows[i], cols[j], c) : base_distance(cols[j], rows[i], c);
        cost(i, j) = power(d / c, p.order);
      }
    const auto a = solve_assignment(cost);
    assert(a.has_value());
    for (Eigen::Index i = 0; i < m; ++i) total += cost(i, a->col_of_row[static_cast<std::size_t>(i)]);
  }
  const double mean = (total + static_cast<double>(n - m)) / static_cast<double>(n);
  return c * power(mean, 1.0 / p.order);
}

/// First step of the window ending at t (as a wide integer: t - W + 1 may be below INT_MIN).
long long window_start(int t, int window) { return static_cast<long long>(t) - window + 1; }

/// The spans of the tracks with at least one point in [first, last], ordered by id.
std::vector<Span> in_window(const std::vector<TrackHistory>& tracks, long long first, int last) {
  std::vector<std::pair<const std::string*, Span>> found;
  for (const auto& tr : tracks) {
    const auto& pts = tr.points;
    assert(std::adjacent_find(pts.begin(), pts.end(), [](const TrackPoint& u, const TrackPoint& v) {
             return u.t >= v.t;
           }) == pts.end());
    if (pts.empty() || pts.back().t < first || pts.front().t > last) continue;
    const auto b = std::lower_bound(pts.begin(), pts.end(), first,
                                    [](const TrackPoint& q, long long s) { return q.t < s; });
    const auto e = std::upper_bound(b, pts.end(), last, [](int s, const TrackPoint& q) { return s < q.t; });
    if (b == e) continue;
    found.push_back({&tr.id, Span{&*b, &*b + (e - b)}});
  }
  std::stable_sort(found.begin(), found.end(), [](const auto& u, const auto& v) { return *u.first < *v.first; });
  std::vector<Span> out;
  out.reserve(found.size());
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

}  // namespace

Validation Ospa2Params::validate() const {
  if (!is_finite(cutoff_m) || cutoff_m <= 0.0) return ParamError{"/cutoff", "must be a finite number > 0"};
  if (!is_finite(order) || order < 1.0) return ParamError{"/order", "must be a finite number >= 1"};
  if (window < 1) return ParamError{"/window", "must be an integer >= 1"};
  return std::nullopt;
}

double ospa2_at(const std::vector<TrackHistory>& truth, const std::vector<TrackHistory>& est, int t,
                const Ospa2Params& p) {
  assert(!p.validate());
  const long long first = window_start(t, p.window);
  return ospa2_window(in_window(truth, first, t), in_window(est, first, t), p);
}

std::vector<double> ospa2_curve(const std::vector<TrackHistory>& truth, const std::vector<TrackHistory>& est,
                                int T, const Ospa2Params& p) {
  std::vector<double> out;
  if (T <= 0) return out;
  out.reserve(static_cast<std::size_t>(T));
  for (int t = 0; t < T; ++t) out.push_back(ospa2_at(truth, est, t, p));
  return out;
}

Ospa2Accumulator::Ospa2Accumulator(Ospa2Params p) : p_(p) { assert(!p_.validate()); }

void Ospa2Accumulator::drop_before(Held& h, long long first) const {
  for (auto it = h.begin(); it != h.end();) {
    auto& pts = it->second;
    const auto keep = std::find_if(pts.begin(), pts.end(), [first](const TrackPoint& q) { return q.t >= first; });
    pts.erase(pts.begin(), keep);
    it = pts.empty() ? h.erase(it) : std::next(it);
  }
}

void Ospa2Accumulator::add_step(int t, const std::vector<std::pair<std::string, Vec2>>& truth,
                                const std::vector<std::pair<std::string, Vec2>>& est) {
  assert(!started_ || t > last_t_);
  started_ = true;
  last_t_ = t;
  const long long first = window_start(t, p_.window);
  drop_before(truth_, first);
  drop_before(est_, first);
  const auto add = [t](Held& h, const std::vector<std::pair<std::string, Vec2>>& points) {
    for (const auto& [id, pos] : points) {
      auto& pts = h[id];
      assert((pts.empty() || pts.back().t < t) && "each id at most once per step");
      pts.push_back(TrackPoint{t, pos});
    }
  };
  add(truth_, truth);
  add(est_, est);

  // std::map iterates by id with the same ordering as in_window's sort.
  const auto spans = [](const Held& h) {
    std::vector<Span> out;
    out.reserve(h.size());
    for (const auto& [id, pts] : h) out.push_back(Span{pts.data(), pts.data() + pts.size()});
    return out;
  };
  value_ = ospa2_window(spans(truth_), spans(est_), p_);
}

}  // namespace unisat
