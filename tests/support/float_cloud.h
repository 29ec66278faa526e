// A particle cloud as the store kept it before schema version 3: float32 x, y, w per point,
// little-endian, one after another (the tests build version-2 rows and bundles with it).
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include "db/cloud_blob.h"

namespace unisat::test {

inline std::string float_blob(const std::vector<unisat::db::CloudPoint>& pts) {
  std::string b;
  for (const auto& p : pts)
    for (float f : {p.x, p.y, p.w}) {
      char c[4];
      std::memcpy(c, &f, 4);
      b.append(c, 4);
    }
  return b;
}

}  // namespace unisat::test
