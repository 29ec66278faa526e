#include "api/formats/tracks_csv.h"

#include <cstdint>

#include "api/formats/csv_fields.h"

namespace unisat::api {

using json = nlohmann::json;
using csv::append_number;
using csv::append_text;
using csv::append_value;

std::string tracks_csv_header() { return "t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y\r\n"; }

void append_tracks_csv(std::string& out, const json& tick, double dt) {
  const json& estimates = tick.at("estimates");
  if (estimates.empty()) return;
  const std::int64_t t = tick.at("t").get<std::int64_t>();
  // The two leading fields are the same on every row of the tick.
  std::string lead = std::to_string(t);
  lead += ',';
  append_number(lead, static_cast<double>(t) * dt);
  lead += ',';
  for (const json& e : estimates) {
    const json& mean = e.at("mean");
    const json& cov = e.at("cov");
    out += lead;
    append_text(out, e.at("label").get_ref<const std::string&>());
    out += ',';
    append_text(out, e.at("kind").get_ref<const std::string&>());
    for (const json* v : {&e.at("r"), &mean.at(0), &mean.at(1), &cov.at(0).at(0), &cov.at(0).at(1),
                          &cov.at(1).at(1)}) {
      out += ',';
      append_value(out, *v);
    }
    out += "\r\n";
  }
}

}  // namespace unisat::api
