#include "server/telemetry/metrics.h"

#include <cstdio>

namespace unisat::server {

namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

void Histogram::observe(double seconds) {
  std::size_t i = 0;
  while (i < kBounds.size() && seconds > kBounds[i]) ++i;
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  sum_us_.fetch_add(static_cast<std::uint64_t>(seconds * 1e6), std::memory_order_relaxed);
}

std::string Histogram::render(const std::string& name, const std::string& help) const {
  std::string out = "# HELP " + name + " " + help + "\n# TYPE " + name + " histogram\n";
  std::uint64_t cum = 0;
  for (std::size_t i = 0; i < kBounds.size(); ++i) {
    cum += counts_[i].load(std::memory_order_relaxed);
    out.append(name).append("_bucket{le=\"").append(number(kBounds[i])).append("\"} ").append(std::to_string(cum));
    out += '\n';
  }
  cum += counts_[kBounds.size()].load(std::memory_order_relaxed);
  out.append(name).append("_bucket{le=\"+Inf\"} ").append(std::to_string(cum)).append("\n");
  out.append(name).append("_sum ").append(number(static_cast<double>(sum_us_.load()) * 1e-6)).append("\n");
  out.append(name).append("_count ").append(std::to_string(cum)).append("\n");
  return out;
}

void Metrics::count_response(int status) {
  http_requests.fetch_add(1, std::memory_order_relaxed);
  const int c = status / 100;
  if (c >= 1 && c <= 5) http_by_class[static_cast<std::size_t>(c)].fetch_add(1, std::memory_order_relaxed);
}

void Metrics::count_route(const std::string& method, const std::string& route, int status) {
  std::lock_guard lock(routes_m_);
  ++by_route_[{method, route, status}];
}

std::string Metrics::render_routes() const {
  std::string out = "# HELP unisat_http_requests_total HTTP requests by method, route and status\n"
                    "# TYPE unisat_http_requests_total counter\n";
  std::lock_guard lock(routes_m_);
  for (const auto& [key, n] : by_route_) {
    const auto& [method, route, status] = key;
    out += "unisat_http_requests_total{method=\"" + method + "\",route=\"" + route + "\",status=\"" +
           std::to_string(status) + "\"} " + std::to_string(n) + "\n";
  }
  return out;
}

std::string metric_line(const std::string& name, const std::string& type, const std::string& help, double value) {
  std::string out = "# HELP " + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
  out.append(name).append(" ").append(number(value)).append("\n");
  return out;
}

}  // namespace unisat::server
