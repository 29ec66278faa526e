#include "server/cli/svg_plot.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace unisat::cli {
namespace {

const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string fmt(const char* f, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

std::string ospa2_svg(const std::vector<Aggregate>& aggs, double cutoff_m) {
  std::vector<std::string> scenarios, planners;
  for (const auto& a : aggs) {
    if (std::find(scenarios.begin(), scenarios.end(), a.scenario) == scenarios.end()) scenarios.push_back(a.scenario);
    if (std::find(planners.begin(), planners.end(), a.planner) == planners.end()) planners.push_back(a.planner);
  }
  const int cols = std::min<int>(3, static_cast<int>(std::max<std::size_t>(1, scenarios.size())));
  const int rows = (static_cast<int>(scenarios.size()) + cols - 1) / cols;
  const double pw = 360, ph = 240, ml = 50, mt = 30, iw = 290, ih = 170;
  const double W = cols * pw, H = std::max(1, rows) * ph + 30;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(static_cast<int>(W)) +
                  "\" height=\"" + std::to_string(static_cast<int>(H)) +
                  "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (std::size_t si = 0; si < scenarios.size(); ++si) {
    const double ox = (si % cols) * pw + ml, oy = (si / cols) * ph + mt;
    std::size_t T = 1;
    for (const auto& a : aggs)
      if (a.scenario == scenarios[si]) T = std::max(T, a.ospa2_curve_mean.size());
    auto X = [&](std::size_t t) { return ox + iw * static_cast<double>(t) / static_cast<double>(std::max<std::size_t>(1, T - 1)); };
    auto Y = [&](double v) { return oy + ih - ih * std::clamp(v / cutoff_m, 0.0, 1.0); };
    s += "<text x=\"" + std::to_string(ox) + "\" y=\"" + std::to_string(oy - 10) + "\" font-weight=\"bold\">" +
         scenarios[si] + "</text>\n";
    s += "<rect x=\"" + std::to_string(ox) + "\" y=\"" + std::to_string(oy) + "\" width=\"" + std::to_string(iw) +
         "\" height=\"" + std::to_string(ih) + "\" fill=\"none\" stroke=\"#999\"/>\n";
    for (int k = 0; k <= 5; ++k) {
      const double v = cutoff_m * k / 5.0;
      s += "<text x=\"" + std::to_string(ox - 5) + "\" y=\"" + std::to_string(Y(v) + 4) +
           "\" text-anchor=\"end\">" + fmt("%.0f", v, 0) + "</text>\n";
    }
    s += "<text x=\"" + std::to_string(ox + iw) + "\" y=\"" + std::to_string(oy + ih + 14) +
         "\" text-anchor=\"end\">t = " + std::to_string(T - 1) + "</text>\n";
    s += "<text x=\"" + std::to_string(ox) + "\" y=\"" + std::to_string(oy + ih + 14) + "\">t = 0</text>\n";
    for (const auto& a : aggs) {
      if (a.scenario != scenarios[si]) continue;
      const auto pi = static_cast<std::size_t>(std::find(planners.begin(), planners.end(), a.planner) - planners.begin());
      const char* col = kColours[pi % 6];
      // Confidence band: upper edge forward, lower edge back.
      std::string band, line;
      for (std::size_t t = 0; t < a.ospa2_curve_mean.size(); ++t)
        band += fmt("%.1f,%.1f ", X(t), Y(a.ospa2_curve_mean[t] + a.ospa2_curve_ci95[t]));
      for (std::size_t t = a.ospa2_curve_mean.size(); t-- > 0;)
        band += fmt("%.1f,%.1f ", X(t), Y(a.ospa2_curve_mean[t] - a.ospa2_curve_ci95[t]));
      for (std::size_t t = 0; t < a.ospa2_curve_mean.size(); ++t) line += fmt("%.1f,%.1f ", X(t), Y(a.ospa2_curve_mean[t]));
      s += std::string("<polygon points=\"") + band + "\" fill=\"" + col + "\" fill-opacity=\"0.2\" stroke=\"none\"/>\n";
      s += std::string("<polyline points=\"") + line + "\" fill=\"none\" stroke=\"" + col + "\" stroke-width=\"1.5\"/>\n";
    }
  }
  // Legend.
  for (std::size_t pi = 0; pi < planners.size(); ++pi) {
    const double x = 10 + 160.0 * static_cast<double>(pi), y = H - 12;
    s += std::string("<rect x=\"") + std::to_string(x) + "\" y=\"" + std::to_string(y - 9) +
         "\" width=\"14\" height=\"10\" fill=\"" + kColours[pi % 6] + "\"/>\n";
    s += "<text x=\"" + std::to_string(x + 20) + "\" y=\"" + std::to_string(y) + "\">" + planners[pi] +
         " (mean OSPA(2), m, 95% band)</text>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace unisat::cli
