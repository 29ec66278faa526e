// The check every parser's fuzz target makes of a refusal: the field is a JSON pointer ("" or
// starting with '/') and there is a reason.
#pragma once

#include <string>

#include "engine/core/param_error.h"

namespace unisat::fuzz {

/// "" when `e` is well formed, otherwise what is wrong with it.
inline std::string param_error_problem(const ParamError& e) {
  if (!e.field.empty() && e.field[0] != '/') return "the field is not a JSON pointer: " + e.field;
  if (e.reason.empty()) return "an error without a reason at " + e.field;
  return "";
}

}  // namespace unisat::fuzz
