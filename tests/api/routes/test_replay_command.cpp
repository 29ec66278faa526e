// Replay WebSocket commands: each kind, the errors with their pointers, and that no input,
// however broken or deep, throws.
#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <random>
#include <string>

#include "api/routes/replay_command.h"

using namespace unisat;
using namespace unisat::api;
using Kind = ReplayCommand::Kind;

namespace {

ReplayCommand ok(const std::string& text) {
  auto r = parse_replay_command(text);
  if (auto* e = std::get_if<ParamError>(&r)) FAIL(text << " -> " << e->field << ": " << e->reason);
  return std::get<ReplayCommand>(r);
}

ParamError error_of(const std::string& text) {
  auto r = parse_replay_command(text);
  if (!std::holds_alternative<ParamError>(r)) FAIL(text << " was accepted");
  return std::get<ParamError>(r);
}

/// `levels` nested arrays around a number.
std::string nested(int levels) {
  return std::string(static_cast<std::size_t>(levels), '[') + "0" +
         std::string(static_cast<std::size_t>(levels), ']');
}

}  // namespace

TEST_CASE("every command kind", "[replay_command]") {
  CHECK(ok(R"({"type":"pause"})").kind == Kind::Pause);
  CHECK(ok(R"( {"type" : "resume"} )").kind == Kind::Resume);

  const auto tick = ok(R"({"type":"seek","tick":42})");
  CHECK(tick.kind == Kind::Seek);
  CHECK(tick.tick == 42);
  CHECK_FALSE(tick.time);
  CHECK(ok(R"({"type":"seek","tick":0})").tick == 0);
  CHECK(ok(R"({"type":"seek","tick":7.0})").tick == 7);  // integral numbers, as every integer field
  CHECK(ok(R"({"type":"seek","tick":2147483647})").tick == 2147483647);

  const auto time = ok(R"({"type":"seek","time":12.5})");
  CHECK(time.kind == Kind::Seek);
  CHECK(time.time == 12.5);
  CHECK_FALSE(time.tick);
  CHECK(ok(R"({"type":"seek","time":0})").time == 0.0);
  CHECK_FALSE(std::signbit(*ok(R"({"type":"seek","time":-0.0})").time));

  const auto speed = ok(R"({"type":"speed","speed":2.5})");
  CHECK(speed.kind == Kind::Speed);
  CHECK(speed.speed == 2.5);
  CHECK(ok(R"({"type":"speed","speed":0.25})").speed == kMinReplaySpeed);
  CHECK(ok(R"({"type":"speed","speed":16})").speed == kMaxReplaySpeed);

  const auto rev = ok(R"({"type":"direction","direction":"reverse"})");
  CHECK(rev.kind == Kind::Direction);
  CHECK(rev.reverse);
  CHECK_FALSE(ok(R"({"direction":"forward","type":"direction"})").reverse);  // key order is free
}

TEST_CASE("errors name the field", "[replay_command]") {
  const std::pair<const char*, const char*> cases[] = {
      {"", ""},
      {"pause", ""},
      {R"({"type":"pause"} x)", ""},
      {R"({"type":"pause")", ""},
      {"[]", ""},
      {R"("pause")", ""},
      {"null", ""},
      {"{}", "/type"},
      {R"({"type":5})", "/type"},
      {R"({"type":null})", "/type"},
      {R"({"type":"jump"})", "/type"},
      {R"({"type":"PAUSE"})", "/type"},
      {R"({"type":"pause","tick":3})", "/tick"},
      {R"({"type":"resume","extra":null})", "/extra"},
      {R"({"type":"seek"})", ""},
      {R"({"type":"seek","tick":1,"time":1})", "/time"},
      {R"({"type":"seek","tick":-1})", "/tick"},
      {R"({"type":"seek","tick":1.5})", "/tick"},
      {R"({"type":"seek","tick":"3"})", "/tick"},
      {R"({"type":"seek","tick":true})", "/tick"},
      {R"({"type":"seek","tick":null})", "/tick"},
      {R"({"type":"seek","tick":2147483648})", "/tick"},
      {R"({"type":"seek","tick":1e300})", "/tick"},
      {R"({"type":"seek","tick":18446744073709551616})", "/tick"},  // beyond uint64: a double
      {R"({"type":"seek","tick":-9223372036854775809})", "/tick"},
      {R"({"type":"seek","time":-0.5})", "/time"},
      {R"({"type":"seek","time":"1"})", "/time"},
      {R"({"type":"seek","time":[1]})", "/time"},
      {R"({"type":"seek","time":1e400})", ""},  // beyond double: not JSON here
      {R"({"type":"seek","time":NaN})", ""},
      {R"({"type":"seek","time":nan})", ""},
      {R"({"type":"seek","time":Infinity})", ""},
      {R"({"type":"seek","time":-Infinity})", ""},
      {R"({"type":"seek","time":0x10})", ""},
      {R"({"type":"seek","tick":3,"frame":2})", "/frame"},
      {R"({"type":"speed"})", "/speed"},
      {R"({"type":"speed","speed":0.2})", "/speed"},
      {R"({"type":"speed","speed":0})", "/speed"},
      {R"({"type":"speed","speed":-1})", "/speed"},
      {R"({"type":"speed","speed":16.0001})", "/speed"},
      {R"({"type":"speed","speed":"2"})", "/speed"},
      {R"({"type":"speed","speed":1e308})", "/speed"},
      {R"({"type":"direction"})", "/direction"},
      {R"({"type":"direction","direction":"sideways"})", "/direction"},
      {R"({"type":"direction","direction":true})", "/direction"},
      {R"({"type":"direction","direction":"reverse","speed":2})", "/speed"},
      {"{\"type\":\"\xff\"}", ""},       // not UTF-8
      {R"({"type":"pause"/*c*/})", ""},  // no comments
  };
  for (const auto& [text, field] : cases) {
    INFO(text);
    CHECK(error_of(text).field == field);
  }
  CHECK(error_of("not json").reason == "is not valid JSON");
  CHECK(error_of("[1]").reason == "must be an object, not an array");
  const auto type = error_of(R"({"type":"jump"})");
  for (const char* k : {"pause", "resume", "seek", "speed", "direction"})
    CHECK(type.reason.find(k) != std::string::npos);
  CHECK(error_of(R"({"type":"pause","x":1})").reason == "is not a known field");
}

TEST_CASE("deep nesting is cut while parsing, long texts are refused", "[replay_command]") {
  // 16 levels in all are parsed (the command's own object is the first); the error is then the
  // unknown field. One more and the text is refused as too deep.
  CHECK(error_of(R"({"type":"pause","x":)" + nested(15) + "}").field == "/x");
  const auto deep = error_of(R"({"type":"pause","x":)" + nested(16) + "}");
  CHECK(deep.field == "");
  CHECK(deep.reason == "nests deeper than 16 levels");
  CHECK(error_of(nested(2000)).reason == "nests deeper than 16 levels");
  CHECK(error_of(std::string(4000, '{')).field == "");
  CHECK(error_of(std::string(4000, '[')).field == "");
  const std::string pad(kMaxReplayCommandBytes, ' ');
  CHECK(error_of(R"({"type":"pause"})" + pad).reason == "is longer than 4096 bytes");
  CHECK(error_of(std::string(1000000, '[')).field == "");
  // Just within the length limit, whitespace around a command is fine.
  CHECK(ok(std::string(kMaxReplayCommandBytes - 16, ' ') + R"({"type":"pause"})").kind ==
        Kind::Pause);
}

TEST_CASE("no input throws: random bytes and mutated commands", "[replay_command]") {
  const std::string seeds[] = {R"({"type":"pause"})",
                               R"({"type":"seek","tick":42})",
                               R"({"type":"seek","time":1.5e3})",
                               R"({"type":"speed","speed":0.25})",
                               R"({"type":"direction","direction":"reverse"})",
                               R"({"type":"seek","time":[[[[{"a":[1,2,{"b":null}]}]]]]})"};
  const std::string alphabet =
      std::string("{}[]\":,.-+eE0123456789 \t\ntruefalsnul\\/u\xff\x80") + '\0' + "abc";
  std::mt19937 rng(12345);
  auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  int accepted = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string text;
    if (round % 4 == 0) {  // random bytes
      const std::size_t n = pick(40);
      for (std::size_t i = 0; i < n; ++i) text += static_cast<char>(pick(256));
    } else {  // a command with a few edits
      text = seeds[pick(std::size(seeds))];
      for (std::size_t e = 0, edits = 1 + pick(4); e < edits && !text.empty(); ++e) {
        const std::size_t at = pick(text.size());
        const char c = alphabet[pick(alphabet.size())];
        switch (pick(3)) {
          case 0:
            text[at] = c;
            break;
          case 1:
            text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c);
            break;
          default:
            text.erase(at, 1);
            break;
        }
      }
    }
    std::variant<ReplayCommand, ParamError> r;
    REQUIRE_NOTHROW(r = parse_replay_command(text));
    if (const auto* c = std::get_if<ReplayCommand>(&r)) {
      ++accepted;
      // Whatever got through is a command a replay can act on.
      if (c->kind == Kind::Seek) CHECK(c->tick.has_value() != c->time.has_value());
      if (c->kind == Kind::Speed)
        CHECK((c->speed >= kMinReplaySpeed && c->speed <= kMaxReplaySpeed));
      if (c->time) CHECK((std::isfinite(*c->time) && *c->time >= 0));
      if (c->tick) CHECK(*c->tick >= 0);
    }
  }
  CHECK(accepted > 0);  // the mutations do not all break the commands
}
