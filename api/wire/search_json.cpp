#include "api/wire/search_json.h"

namespace unisat::api {

using json = nlohmann::json;

json areas_json(const SearchStatus& s) {
  json a = json::array();
  for (const auto& x : s.areas)
    a.push_back({{"cluster", x.cluster},
                 {"name", x.name},
                 {"expected_start", x.expected_start},
                 {"expected", x.expected},
                 {"poa_start", x.poa_start},
                 {"poa", x.poa},
                 {"pod", x.pod()},
                 {"pod_detection", x.pod_detection()},
                 {"pod_negative", x.pod_negative()},
                 {"pos", x.pos()},
                 {"found", x.found}});
  return a;
}

json mission_summary_json(const SearchStatus& s) {
  double start = 0.0;
  for (const auto& x : s.areas) start += x.expected_start;
  return {{"p_all_found", s.p_all_found},
          {"expected_remaining", s.expected_remaining},
          {"expected_start", start},
          {"found", s.found_prior + s.found_outside},
          {"found_prior", s.found_prior},
          {"found_outside", s.found_outside}};
}

json outlook_json(const PlanOutlook& o) {
  return {{"horizon", o.horizon},
          {"now", {{"mission", mission_summary_json(o.now)}, {"areas", areas_json(o.now)}}},
          {"predicted", {{"mission", mission_summary_json(o.end)}, {"areas", areas_json(o.end)}}}};
}

}  // namespace unisat::api
