#include "engine/belief/label.h"

#include <charconv>

namespace unisat {

std::optional<Label> parse_label(const std::string& s) {
  if (s.size() < 4 || (s[0] != 'c' && s[0] != 'b')) return std::nullopt;
  const auto colon = s.find(':');
  if (colon == std::string::npos) return std::nullopt;
  int a = 0, b = 0;
  const char* first = s.data() + 1;
  const char* mid = s.data() + colon;
  const char* last = s.data() + s.size();
  auto r1 = std::from_chars(first, mid, a);
  if (r1.ec != std::errc() || r1.ptr != mid) return std::nullopt;
  auto r2 = std::from_chars(mid + 1, last, b);
  if (r2.ec != std::errc() || r2.ptr != last) return std::nullopt;
  return Label{s[0] == 'c' ? Label::Kind::Prior : Label::Kind::Birth, a, b};
}

}  // namespace unisat
