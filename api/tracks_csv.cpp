#include "api/tracks_csv.h"

#include <charconv>
#include <cstdint>

namespace unisat::api {
namespace {

using json = nlohmann::json;

/// The shortest text that reads back as `x` exactly ("0.1", "1e-09", "1200").
void append_number(std::string& out, double x) {
  char buf[32];  // the longest shortest form of a double is 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

/// A number of the message: a JSON number as the double it holds, null (a NaN) as "".
void append_value(std::string& out, const json& v) {
  if (v.is_null()) return;
  if (v.is_number_integer()) {
    out += v.dump();  // an integer exactly, even beyond 2^53
    return;
  }
  append_number(out, v.get<double>());
}

/// A text field, quoted (with quotes doubled) only when RFC 4180 needs it.
void append_text(std::string& out, const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

}  // namespace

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
