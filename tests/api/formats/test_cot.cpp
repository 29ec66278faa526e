// Cursor on Target events: parsed back with a tiny XML reader (elements, attributes, text,
// the five entities and character references), checking the attributes, stable uids across
// ticks, ordered ISO 8601 times, ce from a known covariance, and the escaping of hostile text.
#include <catch2/catch.hpp>
#include <cctype>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "api/formats/cot.h"

using nlohmann::json;
using namespace unisat;
using namespace unisat::api;

namespace {

const GeoOrigin kOrigin{-33.9, 151.2, 40.0};
constexpr std::int64_t kNow = 1714564800250;  // 2024-05-01T12:00:00.250Z

json estimate(const std::string& label, double r, double x, double y, json cov) {
  return {{"label", label}, {"kind", "gm"}, {"r", r}, {"mean", {x, y}}, {"cov", std::move(cov)}};
}
json tick(json estimates) {
  return {{"type", "tick"}, {"t", 4}, {"estimates", std::move(estimates)}};
}

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;
  std::vector<Element> children;
  const Element& child(const std::string& n) const {
    for (const Element& c : children)
      if (c.name == n) return c;
    FAIL("no element <" << n << "> in <" << name << ">");
    return *this;
  }
};

/// A strict reader of the XML we write: no comments, declarations or whitespace between tags.
class Reader {
 public:
  explicit Reader(const std::string& s) : s_(s) {}
  Element document() {
    Element e = element();
    REQUIRE(at_ == s_.size());
    return e;
  }

 private:
  char peek() const { return at_ < s_.size() ? s_[at_] : '\0'; }
  void expect(char c) {
    INFO("at " << at_ << " of " << s_);
    REQUIRE(peek() == c);
    ++at_;
  }
  std::string name() {
    const std::size_t from = at_;
    while (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '_' || peek() == '-')
      ++at_;
    REQUIRE(at_ > from);
    return s_.substr(from, at_ - from);
  }
  /// Character data up to `end`, with entities decoded; a raw '<' or '&' is an error.
  std::string chars(char end) {
    std::string out;
    while (peek() != end) {
      const char c = peek();
      REQUIRE(c != '\0');
      REQUIRE(c != '<');
      REQUIRE(c != '\n');  // one line
      if (c != '&') {
        out += c;
        ++at_;
        continue;
      }
      const auto semi = s_.find(';', at_);
      REQUIRE(semi != std::string::npos);
      const std::string ent = s_.substr(at_ + 1, semi - at_ - 1);
      static const std::map<std::string, char> named{
          {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
      if (auto it = named.find(ent); it != named.end()) {
        out += it->second;
      } else {
        REQUIRE(ent.size() > 1);
        REQUIRE(ent[0] == '#');
        out += static_cast<char>(std::strtol(ent.c_str() + 1, nullptr, 10));
      }
      at_ = semi + 1;
    }
    return out;
  }
  Element element() {
    Element e;
    expect('<');
    e.name = name();
    while (peek() == ' ') {
      ++at_;
      const std::string key = name();
      expect('=');
      expect('"');
      REQUIRE(e.attrs.count(key) == 0);
      e.attrs[key] = chars('"');
      expect('"');
    }
    if (peek() == '/') {
      ++at_;
      expect('>');
      return e;
    }
    expect('>');
    while (s_.compare(at_, 2, "</") != 0) {
      if (peek() == '<')
        e.children.push_back(element());
      else
        e.text += chars('<');
    }
    at_ += 2;
    REQUIRE(name() == e.name);
    expect('>');
    return e;
  }
  const std::string& s_;
  std::size_t at_ = 0;
};

Element parse(const std::string& xml) { return Reader(xml).document(); }

}  // namespace

TEST_CASE("ISO 8601 UTC times with milliseconds", "[cot]") {
  CHECK(iso8601_utc_ms(0) == "1970-01-01T00:00:00.000Z");
  CHECK(iso8601_utc_ms(-1) == "1969-12-31T23:59:59.999Z");
  CHECK(iso8601_utc_ms(951782400000) == "2000-02-29T00:00:00.000Z");
  CHECK(iso8601_utc_ms(kNow) == "2024-05-01T12:00:00.250Z");
  CHECK(iso8601_utc_ms(253402300799999) == "9999-12-31T23:59:59.999Z");
}

TEST_CASE("an event per estimate, with every attribute", "[cot]") {
  const json e = estimate("c0:1", 0.875, 120.5, -340.25, {{250, 150}, {150, 250}});
  const auto xml = cot_event(kOrigin, e, {"m42", "north search"}, kNow, 30);
  REQUIRE(xml);
  CHECK(xml->find('\n') == std::string::npos);
  const Element ev = parse(*xml);
  CHECK(ev.name == "event");
  CHECK(ev.attrs == std::map<std::string, std::string>{{"version", "2.0"},
                                                       {"uid", "unisat-m42-c0:1"},
                                                       {"type", "a-u-G"},
                                                       {"how", "m-f"},
                                                       {"time", "2024-05-01T12:00:00.250Z"},
                                                       {"start", "2024-05-01T12:00:00.250Z"},
                                                       {"stale", "2024-05-01T12:00:30.250Z"}});
  REQUIRE(ev.children.size() == 2);
  const Element& pt = ev.child("point");
  CHECK(pt.children.empty());
  REQUIRE(pt.attrs.size() == 5);
  const GeoPoint g = EnuFrame(kOrigin).from_plane({120.5, -340.25});
  CHECK(std::strtod(pt.attrs.at("lat").c_str(), nullptr) == Approx(g.lat).margin(1e-9));
  CHECK(std::strtod(pt.attrs.at("lon").c_str(), nullptr) == Approx(g.lon).margin(1e-9));
  CHECK(pt.attrs.at("lat").find('e') == std::string::npos);  // fixed notation
  CHECK(pt.attrs.at("hae") == "9999999.0");
  CHECK(pt.attrs.at("le") == "9999999.0");
  // Eigenvalues 400 and 100: ce = sqrt(400) = 20 m (1 sigma).
  CHECK(std::strtod(pt.attrs.at("ce").c_str(), nullptr) == 20.0);
  const Element& detail = ev.child("detail");
  REQUIRE(detail.children.size() == 2);
  CHECK(detail.child("remarks").text == "c0:1 r=0.875");
  // TAK shows the contact's callsign beside the marker: the mission's name and the label.
  CHECK(detail.child("contact").attrs == std::map<std::string, std::string>{{"callsign", "north search c0:1"}});
  // Without a name, the label alone.
  const auto unnamed = cot_event(kOrigin, e, {"m42", ""}, kNow, 30);
  REQUIRE(unnamed);
  CHECK(parse(*unnamed).child("detail").child("contact").attrs.at("callsign") == "c0:1");
}

TEST_CASE("ce is sqrt(lambda_max), to the millimetre, and unknown without a covariance",
          "[cot]") {
  auto ce = [](json cov) {
    const auto xml = cot_event(kOrigin, estimate("c0:1", 1, 0, 0, std::move(cov)), {"m", ""}, kNow, 10);
    REQUIRE(xml);
    return parse(*xml).child("point").attrs.at("ce");
  };
  CHECK(ce({{9, 0}, {0, 4}}) == "3");
  CHECK(ce({{4, 0}, {0, 9}}) == "3");
  CHECK(ce({{2, 0}, {0, 2}}) == "1.414");  // sqrt(2) = 1.4142...
  CHECK(ce({{0, 0}, {0, 0}}) == "0");
  json nulled = {{9, 0}, {0, 4}};
  nulled[0][1] = nullptr;
  CHECK(ce(nulled) == "9999999.0");
}

TEST_CASE("uids are stable across ticks, times ordered, one line per event", "[cot]") {
  const json t1 = tick(json::array({estimate("c0:1", 0.5, 10, 10, {{4, 0}, {0, 4}}),
                                    estimate("b3:0", 0.9, 50, 60, {{4, 0}, {0, 4}}),
                                    estimate("c1:1", 0.2, 0, 0, {{4, 0}, {0, 4}})}));
  json t2 = tick(json::array({estimate("b3:0", 0.95, 52, 61, {{3, 0}, {0, 3}}),
                              estimate("c0:1", 0.4, 11, 9, {{5, 0}, {0, 5}})}));
  json with_null = t1;
  with_null["estimates"][2]["mean"][1] = nullptr;  // a NaN mean: no event
  const std::string doc1 = cot_events(kOrigin, with_null, {"m7", ""}, kNow, 2.5);
  const std::string doc2 = cot_events(kOrigin, t2, {"m7", ""}, kNow + 1000, 2.5);
  auto lines = [](const std::string& doc) {
    std::vector<Element> out;
    std::size_t at = 0;
    while (at < doc.size()) {
      const auto nl = doc.find('\n', at);
      REQUIRE(nl != std::string::npos);
      out.push_back(parse(doc.substr(at, nl - at)));
      at = nl + 1;
    }
    return out;
  };
  const auto a = lines(doc1), b = lines(doc2);
  REQUIRE(a.size() == 2);
  REQUIRE(b.size() == 2);
  CHECK(a[0].attrs.at("uid") == "unisat-m7-c0:1");
  CHECK(a[1].attrs.at("uid") == "unisat-m7-b3:0");
  CHECK(b[1].attrs.at("uid") == a[0].attrs.at("uid"));
  CHECK(b[0].attrs.at("uid") == a[1].attrs.at("uid"));
  for (const auto* evs : {&a, &b}) {
    for (const Element& ev : *evs) {
      CHECK(ev.attrs.at("time") == ev.attrs.at("start"));
      CHECK(ev.attrs.at("start") < ev.attrs.at("stale"));  // same-width ISO text sorts by time
    }
  }
  CHECK(a[0].attrs.at("stale") == "2024-05-01T12:00:02.750Z");
  CHECK(b[0].attrs.at("time") == "2024-05-01T12:00:01.250Z");
  CHECK(a[0].attrs.at("time") < b[0].attrs.at("time"));
  CHECK(cot_events(kOrigin, tick(json::array()), {"m7", ""}, kNow, 1).empty());
  CHECK_FALSE(cot_event(kOrigin, with_null["estimates"][2], {"m7", ""}, kNow, 1));
}

TEST_CASE("hostile labels and mission ids are escaped", "[cot]") {
  const std::string label = "c0:1\"/><script>&amp;'\t\n\r\x01";
  const std::string mission = "m\"1 <x> & 'y'";
  const auto xml =
      cot_event(kOrigin, estimate(label, 0.5, 0, 0, {{1, 0}, {0, 1}}), {mission, mission}, kNow, 5);
  REQUIRE(xml);
  CHECK(xml->find('\n') == std::string::npos);
  CHECK(xml->find('\r') == std::string::npos);
  CHECK(xml->find('\x01') == std::string::npos);
  CHECK(xml->find("<script") == std::string::npos);
  const Element ev = parse(*xml);
  const std::string kept = "c0:1\"/><script>&amp;'\t\n\r\xEF\xBF\xBD";  // U+FFFD for \x01
  CHECK(ev.attrs.at("uid") == "unisat-" + mission + "-" + kept);
  CHECK(ev.child("detail").child("remarks").text == kept + " r=0.5");
  CHECK(ev.child("detail").child("contact").attrs.at("callsign") == mission + " " + kept);
  CHECK(xml_escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&apos;");
  CHECK(xml_escape("plain c0:1") == "plain c0:1");
  CHECK(xml_escape("caf\xC3\xA9") == "caf\xC3\xA9");  // UTF-8 passes through
}
