// Track labels. Prior labels l_{c,i} belong to cluster c (i = 1..N_c); birth labels are
// born from measurement j of the scan at time t. Printed "c0:1" and "b12:0".
#pragma once

#include <compare>
#include <cstdint>
#include <optional>
#include <string>

namespace unisat {

struct Label {
  enum class Kind : std::uint8_t { Prior, Birth };
  Kind kind = Kind::Prior;
  std::int32_t a = 0;  ///< cluster index (prior) or birth time (birth)
  std::int32_t b = 0;  ///< label index within the cluster, 1-based (prior) or measurement index (birth)

  static Label prior(int cluster, int index) { return {Kind::Prior, cluster, index}; }
  static Label birth(int t, int meas) { return {Kind::Birth, t, meas}; }

  std::string str() const {
    std::string s(1, kind == Kind::Prior ? 'c' : 'b');
    s.append(std::to_string(a)).append(1, ':').append(std::to_string(b));
    return s;
  }
  auto operator<=>(const Label&) const = default;
};

/// Parses "c0:1" / "b12:0"; nullopt when the text is not a label.
std::optional<Label> parse_label(const std::string& s);

}  // namespace unisat
