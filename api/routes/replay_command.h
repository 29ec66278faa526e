// The commands a client sends on a replay WebSocket (GET /missions/{id}/replay), one JSON text
// message each:
//   {"type": "pause"}                      stop at the current tick
//   {"type": "resume"}                     play on from it
//   {"type": "seek", "tick": N}            go to tick N (an integer >= 0), or
//   {"type": "seek", "time": S}            to mission time S seconds (a finite number >= 0);
//                                          exactly one of the two
//   {"type": "speed", "speed": X}          X times mission time, X in 0.25..16
//   {"type": "direction", "direction": "forward" | "reverse"}
// The text comes straight from the network: parse_replay_command never throws, whatever it is
// given, and says what is wrong with a JSON pointer into the message ("/speed").
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <variant>

#include "engine/core/param_error.h"

namespace unisat::api {

inline constexpr double kMinReplaySpeed = 0.25, kMaxReplaySpeed = 16.0;
/// Deepest nesting of arrays and objects a command may have (a command needs 1): anything
/// deeper is rejected while parsing, before a tree is built.
inline constexpr int kMaxReplayCommandDepth = 16;
/// Longest command text, in bytes (a command is a few dozen).
inline constexpr std::size_t kMaxReplayCommandBytes = 4096;

struct ReplayCommand {
  enum class Kind { Pause, Resume, Seek, Speed, Direction } kind = Kind::Pause;
  /// Seek: the tick or the mission time in seconds (exactly one of the two is set).
  std::optional<int> tick;
  std::optional<double> time;
  double speed = 1.0;    ///< Speed
  bool reverse = false;  ///< Direction
};

/// The command in `text`, or what is wrong with it: "" when it is not JSON, too long or too
/// deep, otherwise the pointer to the bad field ("/type" for an unknown type, "/<name>" for a
/// field the type does not take).
std::variant<ReplayCommand, ParamError> parse_replay_command(std::string_view text);

}  // namespace unisat::api
