// Strict readers of JSON fields, shared by the wire-format parsers (api/wire/*_json.cpp and the CLI's
// input files). Every reader takes the value and its JSON pointer in the input ("/filter/dt"),
// and on a wrong value throws Bad, whose ParamError names that pointer and says what is wrong in
// plain English; a parser catches Bad at its public boundary and returns the ParamError.
//
//   T read(const nlohmann::json& value, const std::string& pointer)
//
// is the shape of every reader, so that they compose: list(v, at, max, num), o.req("t", integer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/param_error.h"

namespace unisat::api::json_reader {

/// No limit on the length of a list().
inline constexpr std::size_t kUnbounded = SIZE_MAX;
/// The default reason for a key an Object does not know.
inline constexpr const char* kNotAKnownField = "is not a known field";

/// What the readers throw: the bad field and why.
struct Bad {
  ParamError error;
};
/// Throws Bad{{at, reason}}.
[[noreturn]] void fail(std::string at, std::string reason);

// ---- JSON pointers (RFC 6901) ----

/// One reference token: "~" -> "~0", "/" -> "~1".
std::string token(const std::string& key);
/// `at` + "/" + i: the pointer to element i of the array at `at`.
std::string at_index(const std::string& at, std::size_t i);
/// `at` + "/" + token(key): the pointer to member `key` of the object at `at`.
std::string at_key(const std::string& at, const std::string& key);

/// The type of `v` for messages, with its article: "null", "an integer", "a number" (a
/// non-integer), "a string", "a boolean", "an array", "an object".
std::string kind(const nlohmann::json& v);

// ---- typed readers ----

/// A finite number.
double num(const nlohmann::json& v, const std::string& at);
/// An integer in lo..hi (inclusive). Integral floats (1000.0, 1e3) are accepted; 1.5 is not.
int integer_in(const nlohmann::json& v, const std::string& at, int lo, int hi);
/// integer_in(v, at, INT_MIN, INT_MAX).
int integer(const nlohmann::json& v, const std::string& at);
/// true or false.
bool boolean(const nlohmann::json& v, const std::string& at);
/// A string.
std::string str(const nlohmann::json& v, const std::string& at);
/// A name shown to people (mission, cluster): a string of at most 200 bytes with no control
/// characters (U+0000 to U+001F, U+007F).
std::string name(const nlohmann::json& v, const std::string& at);

/// `v` itself, checked to be an array of at most `max` elements.
const nlohmann::json& array(const nlohmann::json& v, const std::string& at,
                            std::size_t max = kUnbounded);

/// An array of at most `max` elements, each read with `read`.
template <class Read>
auto list(const nlohmann::json& v, const std::string& at, std::size_t max, Read read) {
  using T = decltype(read(v, at));
  array(v, at, max);
  std::vector<T> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(read(v[i], at_index(at, i)));
  return out;
}

/// An object whose keys must all be known: listed in `known`, or in `extra` (accepted but not
/// read here). An unknown key fails at its pointer with `unknown_reason`. Keeps a reference to
/// the JSON value, which must outlive it.
class Object {
 public:
  Object(const nlohmann::json& j, std::string at, std::initializer_list<const char*> known,
         const std::vector<std::string>& extra = {}, const char* unknown_reason = kNotAKnownField);

  /// An object with exactly the keys in `keys`: first an unknown key fails (as in the
  /// constructor), then a missing one, in the order of `keys`, fails with "is required".
  static Object exactly(const nlohmann::json& j, std::string at,
                        std::initializer_list<const char*> keys,
                        const char* unknown_reason = kNotAKnownField);

  /// The pointer to member `key`.
  std::string ptr(const std::string& key) const { return at_key(at_, key); }
  /// Member `key`, or null when it is absent.
  const nlohmann::json* find(const char* key) const;
  /// Member `key`, which is required.
  const nlohmann::json& field(const char* key) const;

  /// A required field, read with `read`.
  template <class Read>
  auto req(const char* key, Read read) const {
    return read(field(key), ptr(key));
  }
  /// An optional field: `out` keeps its value when the field is absent.
  template <class T, class Read>
  void opt(const char* key, T& out, Read read) const {
    if (const nlohmann::json* v = find(key)) out = read(*v, ptr(key));
  }

 private:
  const nlohmann::json& j_;
  std::string at_;
};

}  // namespace unisat::api::json_reader
