#include "api/wire/json_reader.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>

namespace unisat::api::json_reader {

using json = nlohmann::json;

void fail(std::string at, std::string reason) { throw Bad{{std::move(at), std::move(reason)}}; }

std::string token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string at_index(const std::string& at, std::size_t i) {
  std::string out = at;
  out += '/';
  out += std::to_string(i);
  return out;
}

std::string at_key(const std::string& at, const std::string& key) {
  std::string out = at;
  out += '/';
  out += token(key);
  return out;
}

std::string kind(const json& v) {
  if (v.is_null()) return "null";
  const std::string t = v.is_number_integer() ? "integer" : v.type_name();
  std::string out = t == "array" || t == "object" || t == "integer" ? "an " : "a ";
  out += t;
  return out;
}

double num(const json& v, const std::string& at) {
  if (!v.is_number()) fail(at, "must be a number, not " + kind(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(at, "must be a finite number");
  return d;
}

int integer_in(const json& v, const std::string& at, int lo, int hi) {
  std::string range = "must be an integer in ";
  range += std::to_string(lo);
  range += "..";
  range += std::to_string(hi);
  std::int64_t i = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT_MAX)) fail(at, range);  // beyond any hi
    i = static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    i = v.get<std::int64_t>();
  } else {
    const double d = num(v, at);
    if (d != std::floor(d)) fail(at, "must be an integer, not " + v.dump());
    if (d < lo || d > hi) fail(at, range);
    return static_cast<int>(d);
  }
  if (i < lo || i > hi) fail(at, range);
  return static_cast<int>(i);
}

int integer(const json& v, const std::string& at) { return integer_in(v, at, INT_MIN, INT_MAX); }

bool boolean(const json& v, const std::string& at) {
  if (!v.is_boolean()) fail(at, "must be true or false, not " + kind(v));
  return v.get<bool>();
}

std::string str(const json& v, const std::string& at) {
  if (!v.is_string()) fail(at, "must be a string, not " + kind(v));
  return v.get<std::string>();
}

std::string name(const json& v, const std::string& at) {
  std::string s = str(v, at);
  if (s.size() > 200) fail(at, "must be at most 200 bytes long (has " + std::to_string(s.size()) + ")");
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) fail(at, "must not contain control characters (tab, newline, NUL, ...)");
  return s;
}

const json& array(const json& v, const std::string& at, std::size_t max) {
  if (!v.is_array()) fail(at, "must be an array, not " + kind(v));
  if (v.size() > max) {
    std::string reason = "has more than ";
    reason += std::to_string(max);
    reason += " elements";
    fail(at, std::move(reason));
  }
  return v;
}

Object::Object(const json& j, std::string at, std::initializer_list<const char*> known,
               const std::vector<std::string>& extra, const char* unknown_reason)
    : j_(j), at_(std::move(at)) {
  if (!j.is_object()) fail(at_, "must be an object, not " + kind(j));
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }) &&
        std::find(extra.begin(), extra.end(), key) == extra.end())
      fail(ptr(key), unknown_reason);
  }
}

Object Object::exactly(const json& j, std::string at, std::initializer_list<const char*> keys,
                       const char* unknown_reason) {
  Object o(j, std::move(at), keys, {}, unknown_reason);
  for (const char* k : keys) o.field(k);
  return o;
}

const json* Object::find(const char* key) const {
  auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

const json& Object::field(const char* key) const {
  const json* v = find(key);
  if (!v) fail(ptr(key), "is required");
  return *v;
}

}  // namespace unisat::api::json_reader
