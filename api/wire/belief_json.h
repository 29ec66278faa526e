// Wire format of the belief: the filter's per-scan line, LMB components and estimates.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "engine/belief/estimator.h"
#include "engine/belief/factored_glmb.h"
#include "engine/belief/lmb.h"

namespace unisat::api {

/// {"label", "kind", "r", "mean": [x, y], "cov": [[..], [..]]} (position only): the moments
/// of the whole density p_l, `kind` its larger part; a label whose density is a mixture of
/// several parts (lmb.h) also has "parts": [{"kind", "weight", "mean", "cov"}, ...], the SMC
/// part first.
nlohmann::json lmb_component_json(const LmbComponent& c);
/// {"label", "kind", "r", "mean": [x, y], "cov": [[..], [..]]}.
nlohmann::json estimate_json(const Estimate& e);

/// The line `unisat filter` prints per scan:
/// {"t", "cardinality": [p0, p1, ...], "entropy", "hypotheses", "factors", "lmb": [...],
/// "estimates": [...]}.
nlohmann::json belief_line_json(const FactoredGlmb& g, const Lmb& lmb, const std::vector<Estimate>& est,
                                double entropy);

}  // namespace unisat::api
