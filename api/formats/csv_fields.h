// CSV fields as the exports write them (RFC 4180): numbers in the shortest form that reads
// back as the same double, a null (how nlohmann writes a NaN) as an empty field, text quoted
// (quotes doubled) only when it holds a comma, a quote or a line break.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace unisat::api::csv {

void append_number(std::string& out, double x);
/// A JSON number as the double it holds (an integer exactly), null as "".
void append_value(std::string& out, const nlohmann::json& v);
void append_text(std::string& out, const std::string& s);

}  // namespace unisat::api::csv
