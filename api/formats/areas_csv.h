// GET /missions/{id}/areas.csv: the search readout of every stored tick for the
// after-action report, one row per area and tick and one "mission" row per tick (RFC 4180,
// fields as api/formats/csv_fields.h writes them).
//
//   t,time_s,area,cluster,expected_start,expected,poa_start,poa,pod,pod_detection,
//   pod_negative,pos,found,p_all_found,expected_remaining
//
// An area row leaves p_all_found and expected_remaining empty; the mission row leaves
// cluster, the POA and POD fields empty and holds the whole search: expected_start the sum
// of the areas', expected the expected number not found, found every found object (the
// areas' and the rest of the world's).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace unisat::api {

std::string areas_csv_header();

/// Appends the rows of one stored tick (api/wire/tick_json.h: "t", "areas", "mission"); a tick
/// stored before the search readout existed adds nothing.
void append_areas_csv(std::string& out, const nlohmann::json& tick, double dt);

}  // namespace unisat::api
