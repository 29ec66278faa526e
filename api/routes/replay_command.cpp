#include "api/routes/replay_command.h"

#include <climits>
#include <nlohmann/json.hpp>
#include <string>

#include "api/wire/json_reader.h"

namespace unisat::api {
namespace {

using json = nlohmann::json;
using json_reader::fail;
using json_reader::Object;

constexpr const char* kKnownTypes = "pause, resume, seek, speed, direction";

/// `text` parsed, with containers deeper than kMaxReplayCommandDepth cut while parsing (the
/// callback discards them, so no deep tree is ever built or destroyed). Throws Bad.
json parse_text(std::string_view text) {
  if (text.size() > kMaxReplayCommandBytes)
    fail("", "is longer than " + std::to_string(kMaxReplayCommandBytes) + " bytes");
  bool too_deep = false;
  const json::parser_callback_t depth_guard = [&too_deep](int depth, json::parse_event_t event,
                                                          json&) {
    // A container starting at depth d is nesting level d + 1 (the top-level value is at 0).
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxReplayCommandDepth)
      too_deep = true;
    return !too_deep;
  };
  json j;
  try {
    j = json::parse(text.begin(), text.end(), depth_guard, true, false);
  } catch (const json::exception&) {
    // parse_error for bad syntax, out_of_range for a number beyond double ("1e400").
    fail("", "is not valid JSON");
  }
  if (too_deep) fail("", "nests deeper than " + std::to_string(kMaxReplayCommandDepth) + " levels");
  return j;
}

ReplayCommand read(const json& j) {
  if (!j.is_object()) fail("", "must be an object, not " + json_reader::kind(j));
  const auto type_it = j.find("type");
  if (type_it == j.end()) fail("/type", std::string("is required: one of ") + kKnownTypes);
  const std::string type = json_reader::str(*type_it, "/type");
  ReplayCommand c;
  if (type == "pause" || type == "resume") {
    Object(j, "", {"type"});
    c.kind = type == "pause" ? ReplayCommand::Kind::Pause : ReplayCommand::Kind::Resume;
  } else if (type == "seek") {
    const Object o(j, "", {"type", "tick", "time"});
    c.kind = ReplayCommand::Kind::Seek;
    const json* tick = o.find("tick");
    const json* time = o.find("time");
    if (tick && time)
      fail("/time", "cannot be given with \"tick\": seek to a tick or to a time, not both");
    if (!tick && !time)
      fail("", "a seek needs \"tick\" (a tick number) or \"time\" (mission seconds)");
    if (tick) {
      c.tick = json_reader::integer_in(*tick, "/tick", 0, INT_MAX);
    } else {
      const double s = json_reader::num(*time, "/time");
      if (s < 0) fail("/time", "must be a number of mission seconds >= 0");
      c.time = s + 0.0;  // -0 becomes 0
    }
  } else if (type == "speed") {
    const Object o(j, "", {"type", "speed"});
    c.kind = ReplayCommand::Kind::Speed;
    c.speed = o.req("speed", json_reader::num);
    if (!(c.speed >= kMinReplaySpeed && c.speed <= kMaxReplaySpeed))
      fail("/speed", "must be in 0.25..16 (times mission time)");
  } else if (type == "direction") {
    const Object o(j, "", {"type", "direction"});
    c.kind = ReplayCommand::Kind::Direction;
    const std::string d = o.req("direction", json_reader::str);
    if (d != "forward" && d != "reverse") fail("/direction", "must be \"forward\" or \"reverse\"");
    c.reverse = d == "reverse";
  } else {
    fail("/type", std::string("must be one of ") + kKnownTypes);
  }
  return c;
}

}  // namespace

std::variant<ReplayCommand, ParamError> parse_replay_command(std::string_view text) {
  try {
    return read(parse_text(text));
  } catch (const json_reader::Bad& b) {
    return b.error;
  } catch (const json::exception&) {  // not expected: the readers check types before reading
    return ParamError{"", "is not a valid replay command"};
  }
}

}  // namespace unisat::api
