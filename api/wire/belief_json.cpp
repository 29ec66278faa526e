#include "api/wire/belief_json.h"

namespace unisat::api {
namespace {

nlohmann::json pos_cov_json(const Gaussian& g) {
  const Mat2 c = g.pos_cov();
  return nlohmann::json::array({{c(0, 0), c(0, 1)}, {c(1, 0), c(1, 1)}});
}

nlohmann::json moments_json(const Label& label, TrackKind kind, double r, const Gaussian& g) {
  return {{"label", label.str()},
          {"kind", kind_name(kind)},
          {"r", r},
          {"mean", {g.mean(0), g.mean(1)}},
          {"cov", pos_cov_json(g)}};
}

}  // namespace

nlohmann::json lmb_component_json(const LmbComponent& c) {
  nlohmann::json j = moments_json(c.label, c.kind(), c.r, c.moments());
  if (c.mixed()) {
    nlohmann::json parts = nlohmann::json::array();
    auto part = [&](TrackKind kind, double w, const Gaussian& g) {
      parts.push_back({{"kind", kind_name(kind)},
                       {"weight", w},
                       {"mean", {g.mean(0), g.mean(1)}},
                       {"cov", pos_cov_json(g)}});
    };
    if (c.smc_weight > 0.0 && c.cloud) part(TrackKind::Smc, c.smc_weight, c.cloud->moments());
    for (const auto& p : c.gm) part(TrackKind::Gm, p.weight, p.g);
    j["parts"] = std::move(parts);
  }
  return j;
}

nlohmann::json estimate_json(const Estimate& e) { return moments_json(e.label, e.kind, e.r, e.moments); }

nlohmann::json belief_line_json(const FactoredGlmb& g, const Lmb& lmb, const std::vector<Estimate>& est,
                                double entropy) {
  nlohmann::json lmb_j = nlohmann::json::array();
  for (const auto& c : lmb.components) lmb_j.push_back(lmb_component_json(c));
  nlohmann::json est_j = nlohmann::json::array();
  for (const auto& e : est) est_j.push_back(estimate_json(e));
  return {{"t", g.t},
          {"cardinality", g.cardinality()},
          {"entropy", entropy},
          {"hypotheses", g.hypotheses()},
          {"factors", g.factors.size()},
          {"lmb", std::move(lmb_j)},
          {"estimates", std::move(est_j)}};
}

}  // namespace unisat::api
