#include "api/cot.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace unisat::api {
namespace {

using json = nlohmann::json;

double number(const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }

/// The shortest fixed-point text that reads back as `x` (no exponent: "0.000000001").
std::string fixed(double x) {
  char buf[400];  // a fixed double is at most 309 digits before the point
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed);
  return std::string(buf, r.ptr);
}

std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// kCotCeSigmas sqrt(lambda_max) of the covariance's symmetric part, to the millimetre.
std::string circular_error(const json& cov) {
  const double a = number(cov.at(0).at(0)), d = number(cov.at(1).at(1));
  const double b = (number(cov.at(0).at(1)) + number(cov.at(1).at(0))) / 2.0;
  const double lambda_max = (a + d) / 2.0 + std::hypot((a - d) / 2.0, b);
  const double ce = kCotCeSigmas * std::sqrt(std::max(lambda_max, 0.0));
  if (!std::isfinite(ce)) return kCotUnknown;
  return fixed(std::round(ce * 1000.0) / 1000.0);
}

}  // namespace

std::string iso8601_utc_ms(std::int64_t ms) {
  using namespace std::chrono;
  const sys_time<milliseconds> tp{milliseconds{ms}};
  const sys_days day = floor<days>(tp);
  const year_month_day ymd{day};
  const hh_mm_ss<milliseconds> hms{tp - day};
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02d.%03dZ",
                static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                static_cast<unsigned>(ymd.day()), static_cast<int>(hms.hours().count()),
                static_cast<int>(hms.minutes().count()), static_cast<int>(hms.seconds().count()),
                static_cast<int>(hms.subseconds().count()));
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      // Kept as characters, not normalised to spaces as a literal one in an attribute is.
      case '\t':
        out += "&#9;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\r':
        out += "&#13;";
        break;
      default:
        if (c < 0x20)
          out += "\xEF\xBF\xBD";  // U+FFFD: XML 1.0 has no way to write these
        else
          out += ch;
    }
  }
  return out;
}

namespace {

std::optional<std::string> event(const EnuFrame& frame, const json& estimate, const CotMission& mission,
                                 std::int64_t now_ms, double stale_s) {
  assert(std::isfinite(stale_s) && stale_s >= 0.0);
  const json& mean = estimate.at("mean");
  const Vec2 xy(number(mean.at(0)), number(mean.at(1)));
  if (!std::isfinite(xy.x()) || !std::isfinite(xy.y())) return std::nullopt;
  const GeoPoint g = frame.from_plane(xy);
  const std::string& label = estimate.at("label").get_ref<const std::string&>();
  const std::string now = iso8601_utc_ms(now_ms);
  const std::int64_t stale_ms = now_ms + static_cast<std::int64_t>(std::llround(stale_s * 1000.0));
  const double r = number(estimate.at("r"));

  std::string e = "<event version=\"2.0\" uid=\"";
  e += xml_escape("unisat-" + mission.id + "-" + label);
  e += "\" type=\"a-u-G\" how=\"m-f\" time=\"" + now + "\" start=\"" + now + "\" stale=\"";
  e += iso8601_utc_ms(stale_ms);
  e += "\"><point lat=\"" + fixed(std::round(g.lat * 1e9) / 1e9);
  e += "\" lon=\"" + fixed(std::round(g.lon * 1e9) / 1e9);
  e += "\" hae=\"";
  e += kCotUnknown;
  e += "\" ce=\"" + circular_error(estimate.at("cov"));
  e += "\" le=\"";
  e += kCotUnknown;
  e += "\"/><detail><contact callsign=\"";
  e += xml_escape(mission.name.empty() ? label : mission.name + " " + label);
  e += "\"/><remarks>";
  e += xml_escape(label + " r=" + (std::isfinite(r) ? shortest(r) : "unknown"));
  e += "</remarks></detail></event>";
  return e;
}

}  // namespace

std::optional<std::string> cot_event(const GeoOrigin& origin, const json& estimate, const CotMission& mission,
                                     std::int64_t time_ms, double stale_s) {
  return event(EnuFrame(origin), estimate, mission, time_ms, stale_s);
}

std::string cot_events(const GeoOrigin& origin, const json& tick, const CotMission& mission, std::int64_t time_ms,
                       double stale_s) {
  const EnuFrame frame(origin);
  std::string out;
  for (const json& est : tick.at("estimates")) {
    if (auto e = event(frame, est, mission, time_ms, stale_s)) {
      out += *e;
      out += '\n';
    }
  }
  return out;
}

}  // namespace unisat::api
