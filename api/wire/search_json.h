// The search readout on the wire: a tick's `areas` list and `mission` summary, the plan's
// `outlook` (api/formats/areas_csv.h writes the after-action report from the stored ticks).
#pragma once

#include <nlohmann/json.hpp>

#include "engine/belief/search_areas.h"
#include "engine/planning/plan_outlook.h"

namespace unisat::api {

/// One object per prior cluster: cluster, name, expected_start, expected, poa_start, poa,
/// pod, pod_detection, pod_negative, pos, found.
nlohmann::json areas_json(const SearchStatus& s);
/// p_all_found, expected_remaining, expected_start (sum of E0_c), found, found_prior,
/// found_outside.
nlohmann::json mission_summary_json(const SearchStatus& s);
/// {horizon, now: {mission, areas}, predicted: {mission, areas}}.
nlohmann::json outlook_json(const PlanOutlook& o);

}  // namespace unisat::api
