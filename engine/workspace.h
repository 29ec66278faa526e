// The rectangular workspace [0, width] x [0, height] in metres (x east, y north).
#pragma once

#include <algorithm>

#include "engine/param_error.h"
#include "engine/state.h"

namespace unisat {

struct Workspace {
  double width_m = 1216.0;
  double height_m = 1230.0;

  /// 1000 km: far beyond a UAV search area, and small enough that every grid, lane and
  /// sample count derived from it stays a bounded integer.
  static constexpr double kMaxSideM = 1e6;

  Validation validate() const {
    if (!is_finite(width_m) || width_m <= 0.0 || width_m > kMaxSideM)
      return ParamError{"/width", "must be a number in (0, 1000000] metres"};
    if (!is_finite(height_m) || height_m <= 0.0 || height_m > kMaxSideM)
      return ParamError{"/height", "must be a number in (0, 1000000] metres"};
    return std::nullopt;
  }
  bool contains(const Vec2& p) const {
    return p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= width_m && p.y() <= height_m;
  }
  Vec2 clamp(const Vec2& p) const {
    return {std::clamp(p.x(), 0.0, width_m), std::clamp(p.y(), 0.0, height_m)};
  }
};

}  // namespace unisat
