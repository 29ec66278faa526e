// Shared helpers of the filter tests that start from no objects.
#pragma once

#include "engine/belief/glmb_filter.h"
#include "engine/belief/lmb.h"

namespace unisat::test {

/// The existence of label l in the LMB, 0 when it holds no such label.
inline double existence(const Lmb& lmb, const Label& l) {
  for (const auto& c : lmb.components)
    if (c.label == l) return c.r;
  return 0.0;
}

/// A filter of mission m from the empty set for sure (no prior objects), seed 1.
inline GlmbFilter empty_filter(const Mission& m) {
  Glmb empty;
  empty.hyps.push_back(Hypothesis{{}, 0.0});
  return GlmbFilter(m, empty, 1);
}

}  // namespace unisat::test
