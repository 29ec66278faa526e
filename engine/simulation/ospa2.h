// OSPA(2): a distance between a set of true tracks and a set of estimated tracks over a
// sliding window of time steps, used to score multi-target tracking.
//
// Definition (as in our brief). The window ending at step t covers the steps
// k = t - W + 1 .. t (W = window). Only the tracks with at least one point inside the window
// take part: X = {x_1..x_m} (truth), Y = {y_1..y_n} (estimates), swapped if needed so that
// m <= n. The base distance between two tracks x and y is the mean, over the steps K(x, y) of
// the window where at least one of them exists (steps where neither exists are left out), of
//
//   d_c(x_k, y_k) = min(c, ||x_k - y_k||)   when both exist at step k,
//                 = c                       when only one exists,
//
//   d(x, y) = (1 / |K(x, y)|) * sum_{k in K(x, y)} d_c(x_k, y_k)      (so 0 <= d <= c).
//
// OSPA(2) is the OSPA distance of cut-off c and order p between X and Y with that base
// distance, an optimal assignment pi of the m tracks of X to distinct tracks of Y, each of
// the n - m unassigned tracks costing c:
//
//   OSPA2(X, Y) = ( (1/n) * ( min_pi sum_{i=1..m} d(x_i, y_pi(i))^p + c^p * (n - m) ) )^(1/p),
//   OSPA2 = 0 when m = n = 0.
//
// It is evaluated as the equal c * ( (1/n) * ( min_pi sum (d/c)^p + (n - m) ) )^(1/p), so that
// c^p cannot overflow for large orders. The assignment is solved exactly (engine/assignment.h).
//
// Reference: M. Beard, B.-T. Vo, B.-N. Vo, "OSPA(2): Using the OSPA metric to evaluate
// multi-target tracking performance", Proc. International Conference on Control, Automation
// and Information Sciences (ICCAIS), 2017, pp. 86-91. Their time weights are uniform here, and
// their inner OSPA order does not matter because each track has at most one point per step.
//
// Determinism: ospa2_at, ospa2_curve and Ospa2Accumulator share one evaluation path; tracks
// enter it ordered by id and their points by time, so all three give identical bits on the
// same data.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/param_error.h"
#include "engine/core/state.h"

namespace unisat {

struct TrackPoint {
  int t = 0;                   ///< time step
  Vec2 pos_m = Vec2::Zero();   ///< position (metres)
};

/// One track: its id (unique within its set of tracks) and its points, sorted by t with at
/// most one point per step.
struct TrackHistory {
  std::string id;
  std::vector<TrackPoint> points;
};

struct Ospa2Params {
  double cutoff_m = 50.0;  ///< c (metres), > 0
  double order = 1.0;      ///< p, >= 1
  int window = 10;         ///< W (steps), >= 1

  /// Fields "/cutoff", "/order", "/window".
  Validation validate() const;
};

/// OSPA(2) of the window ending at time t (steps t - window + 1 .. t).
/// Preconditions: p.validate() passes; ids unique within truth and within est; each track's
/// points sorted by t with at most one per step.
double ospa2_at(const std::vector<TrackHistory>& truth, const std::vector<TrackHistory>& est, int t,
                const Ospa2Params& p);

/// ospa2_at for t = 0 .. T-1 (empty when T <= 0).
std::vector<double> ospa2_curve(const std::vector<TrackHistory>& truth, const std::vector<TrackHistory>& est,
                                int T, const Ospa2Params& p);

/// Incremental OSPA(2) for a running simulation: add the points of each step in increasing
/// order of t, read the value of the window ending at the last step added. Only the points
/// inside the window are kept, so memory is bounded by the window (times the number of tracks
/// alive in it), not by the length of the run. Gives exactly the values of ospa2_curve on the
/// same data.
class Ospa2Accumulator {
 public:
  /// Precondition: p.validate() passes.
  explicit Ospa2Accumulator(Ospa2Params p);

  /// The positions at step t of the true and the estimated tracks, by id (each id at most
  /// once per list). Precondition: t is greater than the t of the previous call. Steps
  /// that are skipped count as steps where none of the tracks exists.
  void add_step(int t, const std::vector<std::pair<std::string, Vec2>>& truth,
                const std::vector<std::pair<std::string, Vec2>>& est);

  /// OSPA(2) of the window ending at the last step added; 0 before the first step.
  double value() const { return value_; }

  /// Tracks currently held (those with a point inside the window).
  std::size_t tracks_held() const { return truth_.size() + est_.size(); }

 private:
  using Held = std::map<std::string, std::vector<TrackPoint>>;  // id -> points in the window

  void drop_before(Held& h, long long first) const;

  Ospa2Params p_;
  Held truth_, est_;
  bool started_ = false;
  int last_t_ = 0;
  double value_ = 0.0;
};

}  // namespace unisat
