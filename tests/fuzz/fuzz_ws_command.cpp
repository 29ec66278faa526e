// Fuzz target: the text a client sends on a WebSocket. The replay socket's commands
// (api::parse_replay_command, called by server/runtime/replay_session.cpp on every text message) are
// the only such parser: the live stream (server/runtime/mission_session.cpp) answers any text with a
// fixed error without reading it. The raw bytes go in as they arrive, JSON or not, any length.
// An accepted command must be consistent (a seek has exactly one of tick and time, a finite
// time >= 0, a speed in range) and its canonical text must parse to the same command; a refused
// one names its field with a JSON pointer ("" for the text as a whole).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

#include "api/routes/replay_command.h"
#include "param_error_check.h"

namespace {

using json = nlohmann::json;
using namespace unisat;
using Kind = api::ReplayCommand::Kind;

[[noreturn]] void fail(const std::string& what, std::string_view input) {
  std::fprintf(stderr, "fuzz_ws_command: %s\ninput (%zu bytes): %.*s\n", what.c_str(), input.size(),
               static_cast<int>(input.size() < 2000 ? input.size() : 2000), input.data());
  std::abort();
}

/// The command as a client would write it.
std::string canonical(const api::ReplayCommand& c) {
  switch (c.kind) {
    case Kind::Pause:
      return R"({"type":"pause"})";
    case Kind::Resume:
      return R"({"type":"resume"})";
    case Kind::Seek:
      return c.tick ? json{{"type", "seek"}, {"tick", *c.tick}}.dump()
                    : json{{"type", "seek"}, {"time", *c.time}}.dump();
    case Kind::Speed:
      return json{{"type", "speed"}, {"speed", c.speed}}.dump();
    case Kind::Direction:
      return json{{"type", "direction"}, {"direction", c.reverse ? "reverse" : "forward"}}.dump();
  }
  return "";
}

bool same(const api::ReplayCommand& a, const api::ReplayCommand& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Kind::Pause:
    case Kind::Resume:
      return true;
    case Kind::Seek:
      return a.tick == b.tick && a.time == b.time;
    case Kind::Speed:
      return a.speed == b.speed;
    case Kind::Direction:
      return a.reverse == b.reverse;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = api::parse_replay_command(text);
  if (const auto* e = std::get_if<ParamError>(&r)) {
    if (const std::string p = fuzz::param_error_problem(*e); !p.empty()) fail(p, text);
    return 0;
  }
  const auto& c = std::get<api::ReplayCommand>(r);
  if (text.size() > api::kMaxReplayCommandBytes)
    fail("a command longer than the limit was accepted", text);
  if (c.kind == Kind::Seek) {
    if (c.tick.has_value() == c.time.has_value())
      fail("a seek needs exactly one of tick and time", text);
    if (c.tick && *c.tick < 0) fail("a seek to a negative tick", text);
    if (c.time && !(std::isfinite(*c.time) && *c.time >= 0))
      fail("a seek to a time that is not finite and >= 0", text);
  }
  if (c.kind == Kind::Speed &&
      !(c.speed >= api::kMinReplaySpeed && c.speed <= api::kMaxReplaySpeed))
    fail("a speed out of range", text);
  const std::string again_text = canonical(c);
  auto again = api::parse_replay_command(again_text);
  if (!std::holds_alternative<api::ReplayCommand>(again) ||
      !same(std::get<api::ReplayCommand>(again), c))
    fail("the command's canonical text " + again_text + " parses differently", text);
  return 0;
}
