#include "api/formats/areas_csv.h"

#include <cstdint>

#include "api/formats/csv_fields.h"

namespace unisat::api {

using json = nlohmann::json;

std::string areas_csv_header() {
  return "t,time_s,area,cluster,expected_start,expected,poa_start,poa,pod,pod_detection,pod_negative,pos,found,"
         "p_all_found,expected_remaining\r\n";
}

void append_areas_csv(std::string& out, const json& tick, double dt) {
  if (!tick.contains("areas") || !tick.contains("mission")) return;
  const std::int64_t t = tick.at("t").get<std::int64_t>();
  std::string lead = std::to_string(t);
  lead += ',';
  csv::append_number(lead, static_cast<double>(t) * dt);
  lead += ',';
  for (const json& a : tick.at("areas")) {
    out += lead;
    csv::append_text(out, a.at("name").get_ref<const std::string&>());
    out += ',';
    csv::append_value(out, a.at("cluster"));
    for (const char* k :
         {"expected_start", "expected", "poa_start", "poa", "pod", "pod_detection", "pod_negative", "pos", "found"}) {
      out += ',';
      csv::append_value(out, a.at(k));
    }
    out += ",,\r\n";
  }
  const json& m = tick.at("mission");
  out += lead + "mission,,";
  csv::append_value(out, m.at("expected_start"));
  out += ',';
  csv::append_value(out, m.at("expected_remaining"));
  out += ",,,,,,,";
  csv::append_value(out, m.at("found"));
  out += ',';
  csv::append_value(out, m.at("p_all_found"));
  out += ',';
  csv::append_value(out, m.at("expected_remaining"));
  out += "\r\n";
}

}  // namespace unisat::api
