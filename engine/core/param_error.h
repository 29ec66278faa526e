// The result of validating a parameter struct: which field is wrong and why.
#pragma once

#include <optional>
#include <string>

namespace unisat {

/// A bad parameter. `field` is a JSON pointer relative to the struct that was validated
/// ("/p_d"); callers that nest structs prefix their own path ("/sensor" + "/p_d").
struct ParamError {
  std::string field;
  std::string reason;

  ParamError prefixed(const std::string& prefix) const { return {prefix + field, reason}; }
};

using Validation = std::optional<ParamError>;

/// True when x is a finite number (neither NaN nor infinite).
bool is_finite(double x);

}  // namespace unisat
