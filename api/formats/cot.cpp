#include "api/formats/cot.h"

#include "api/wire/tick_team.h"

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

/// What differs between the events of an estimate and of an aircraft.
struct EventParts {
  std::string uid_suffix;  ///< after "unisat-<mission>-"
  const char* type;
  const char* how;
  std::string ce;          ///< metres, or kCotUnknown
  std::string name;        ///< the callsign after the mission's name
  std::string remarks;
};

/// One event at `xy` (finite) with the parts, stamped `now_ms`, stale `stale_s` later.
std::string event_text(const EnuFrame& frame, const Vec2& xy, const EventParts& p, const CotMission& mission,
                       std::int64_t now_ms, double stale_s) {
  assert(std::isfinite(stale_s) && stale_s >= 0.0);
  const GeoPoint g = frame.from_plane(xy);
  const std::string now = iso8601_utc_ms(now_ms);
  const std::int64_t stale_ms = now_ms + static_cast<std::int64_t>(std::llround(stale_s * 1000.0));
  std::string e = "<event version=\"2.0\" uid=\"";
  e += xml_escape("unisat-" + mission.id + "-" + p.uid_suffix);
  e += std::string("\" type=\"") + p.type + "\" how=\"" + p.how + "\" time=\"" + now + "\" start=\"" + now + "\" stale=\"";
  e += iso8601_utc_ms(stale_ms);
  e += "\"><point lat=\"" + fixed(std::round(g.lat * 1e9) / 1e9);
  e += "\" lon=\"" + fixed(std::round(g.lon * 1e9) / 1e9);
  e += "\" hae=\"";
  e += kCotUnknown;
  e += "\" ce=\"" + p.ce;
  e += "\" le=\"";
  e += kCotUnknown;
  e += "\"/><detail><contact callsign=\"";
  e += xml_escape(mission.name.empty() ? p.name : mission.name + " " + p.name);
  e += "\"/><remarks>";
  e += xml_escape(p.remarks);
  e += "</remarks></detail></event>";
  return e;
}

std::optional<std::string> event(const EnuFrame& frame, const json& estimate, const CotMission& mission,
                                 std::int64_t now_ms, double stale_s) {
  const json& mean = estimate.at("mean");
  const Vec2 xy(number(mean.at(0)), number(mean.at(1)));
  if (!std::isfinite(xy.x()) || !std::isfinite(xy.y())) return std::nullopt;
  const std::string& label = estimate.at("label").get_ref<const std::string&>();
  const double r = number(estimate.at("r"));
  return event_text(frame, xy,
                    {label, "a-u-G", "m-f", circular_error(estimate.at("cov")), label,
                     label + " r=" + (std::isfinite(r) ? shortest(r) : "unknown")},
                    mission, now_ms, stale_s);
}

/// The event of one aircraft of the team: uid unisat-<mission>-agent-<name>, type a-f-A-M-F-Q
/// (friendly, air, military fixed wing, UAV), how m-g (machine, GPS: the pose the aircraft
/// reported or the simulator flew), its position with hae and ce unknown.
std::optional<std::string> aircraft_event(const EnuFrame& frame, const TickAircraft& a, const CotMission& mission,
                                          std::int64_t now_ms, double stale_s) {
  if (!std::isfinite(a.pos.x()) || !std::isfinite(a.pos.y())) return std::nullopt;
  return event_text(frame, a.pos,
                    {"agent-" + a.name, "a-f-A-M-F-Q", "m-g", kCotUnknown, a.name,
                     a.action_name.empty() ? a.name : a.name + " " + a.action_name},
                    mission, now_ms, stale_s);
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
  for (const TickAircraft& a : tick_aircraft(tick)) {
    if (auto e = aircraft_event(frame, a, mission, time_ms, stale_s)) {
      out += *e;
      out += '\n';
    }
  }
  return out;
}

}  // namespace unisat::api
