#include "engine/belief/search_areas.h"

#include <cmath>
#include <cstdio>

namespace unisat {

namespace {

SearchStatus start_of(const PopulationPrior& prior) {
  SearchStatus s;
  s.areas.reserve(prior.clusters.size());
  for (std::size_t c = 0; c < prior.clusters.size(); ++c) {
    const Cluster& cl = prior.clusters[c];
    AreaStatus a;
    a.cluster = static_cast<int>(c);
    a.name = cl.name;
    a.expected_start = cl.expected_cardinality();
    a.poa_start = cl.cardinality.empty() ? 0.0 : 1.0 - cl.cardinality[0];
    s.areas.push_back(std::move(a));
  }
  return s;
}

/// The area of a prior label, or null (birth labels, or a cluster the prior does not hold).
AreaStatus* area_of(SearchStatus& s, const Label& l) {
  if (l.kind != Label::Kind::Prior || l.a < 0 || static_cast<std::size_t>(l.a) >= s.areas.size()) return nullptr;
  return &s.areas[static_cast<std::size_t>(l.a)];
}

void finish(SearchStatus& s) {
  for (const auto& a : s.areas) s.found_prior += a.found;
}

}  // namespace

SearchStatus search_status(const FactoredGlmb& belief, const PopulationPrior& prior) {
  SearchStatus s = start_of(prior);
  const std::size_t nc = s.areas.size();
  // P(no unfound object of c) = prod_f q_{f,c}: a cluster's labels start in one factor and
  // factors only merge, but the product holds whatever the factors' layout.
  std::vector<double> none(nc, 1.0);
  std::vector<double> q(nc);
  std::vector<char> has(nc);
  for (const Glmb& f : belief.factors) {
    std::fill(q.begin(), q.end(), 0.0);
    double p_none = 0.0, total = 0.0;
    for (const Hypothesis& h : f.hyps) {
      const double w = std::exp(h.log_w);
      total += w;
      std::fill(has.begin(), has.end(), 0);
      bool any_smc = false;
      for (int i : h.tracks) {
        const Track& tr = f.tracks[static_cast<std::size_t>(i)];
        AreaStatus* a = area_of(s, tr.label);
        if (tr.kind() == TrackKind::Smc) {
          any_smc = true;
          if (a) {
            a->expected += w;
            has[static_cast<std::size_t>(a->cluster)] = 1;
          } else {
            s.expected_remaining += w;  // an SMC birth label (none in today's models)
          }
        } else if (a) {
          a->found += w;
        } else {
          s.found_outside += w;
        }
      }
      if (!any_smc) p_none += w;
      for (std::size_t c = 0; c < nc; ++c)
        if (!has[c]) q[c] += w;
    }
    // Factors are normalised; dividing by the total keeps rounding from compounding.
    if (total > 0.0) {
      s.p_all_found *= p_none / total;
      for (std::size_t c = 0; c < nc; ++c) none[c] *= q[c] / total;
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    s.areas[c].poa = 1.0 - none[c];
    s.expected_remaining += s.areas[c].expected;
  }
  finish(s);
  return s;
}

SearchStatus search_status(const Lmb& lmb, const PopulationPrior& prior) {
  SearchStatus s = start_of(prior);
  std::vector<double> none(s.areas.size(), 1.0);
  for (const LmbComponent& c : lmb.components) {
    const double smc = c.r * c.smc_weight, gm = c.r * (1.0 - c.smc_weight);
    s.p_all_found *= 1.0 - smc;
    AreaStatus* a = area_of(s, c.label);
    if (a) {
      a->expected += smc;
      a->found += gm;
      none[static_cast<std::size_t>(a->cluster)] *= 1.0 - smc;
    } else {
      s.expected_remaining += smc;
      s.found_outside += gm;
    }
  }
  for (std::size_t c = 0; c < s.areas.size(); ++c) {
    s.areas[c].poa = 1.0 - none[c];
    s.expected_remaining += s.areas[c].expected;
  }
  finish(s);
  return s;
}

std::optional<std::string> stop_reason(const StopRule& rule, const SearchStatus& s) {
  char buf[160];
  if (rule.p_all_found && s.p_all_found >= *rule.p_all_found) {
    std::snprintf(buf, sizeof buf, "stop rule p_all_found: P(all found) %.4f >= %g", s.p_all_found, *rule.p_all_found);
    return std::string(buf);
  }
  if (rule.expected_remaining && s.expected_remaining <= *rule.expected_remaining) {
    std::snprintf(buf, sizeof buf, "stop rule expected_remaining: expected objects not found %.4f <= %g",
                  s.expected_remaining, *rule.expected_remaining);
    return std::string(buf);
  }
  return std::nullopt;
}

}  // namespace unisat
