// The server's counters and latency histograms, rendered in the Prometheus text format.
// Every method is thread-safe (atomics).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace unisat::server {

/// A latency histogram with fixed buckets (seconds).
class Histogram {
 public:
  static constexpr std::array<double, 12> kBounds{0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                  0.05,   0.1,   0.25,   0.5,   1.0,  2.5};
  void observe(double seconds);
  /// The exposition lines of metric `name` (with its HELP text).
  std::string render(const std::string& name, const std::string& help) const;

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> counts_{};
  std::atomic<std::uint64_t> sum_us_{0};
};

struct Metrics {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<std::uint64_t> tick_failures{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::array<std::atomic<std::uint64_t>, 6> http_by_class{};  ///< 1xx..5xx at [1..5]
  Histogram tick_seconds;      ///< a whole tick: engine, database, broadcast
  Histogram engine_seconds;    ///< filter + planner
  Histogram filter_seconds;    ///< the filter update of a tick
  Histogram plan_seconds;      ///< a plan (ticks that replanned)
  Histogram db_write_seconds;  ///< write_tick

  void count_response(int status);
  /// One answered request of `route` (a route pattern, "static" or "unmatched").
  void count_route(const std::string& method, const std::string& route, int status);
  /// unisat_http_requests_total{method, route, status} lines.
  std::string render_routes() const;

 private:
  mutable std::mutex routes_m_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> by_route_;
};

/// "# HELP name help\n# TYPE name TYPE\nname value\n".
std::string metric_line(const std::string& name, const std::string& type, const std::string& help, double value);

}  // namespace unisat::server
