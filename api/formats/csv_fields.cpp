#include "api/formats/csv_fields.h"

#include <charconv>

namespace unisat::api::csv {

void append_number(std::string& out, double x) {
  char buf[32];  // the longest shortest form of a double is 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

void append_value(std::string& out, const nlohmann::json& v) {
  if (v.is_null()) return;
  if (v.is_number_integer()) {
    out += v.dump();  // an integer exactly, even beyond 2^53
    return;
  }
  append_number(out, v.get<double>());
}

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

}  // namespace unisat::api::csv
