// The export/import bundle of a whole mission (GET /missions/{id}/export, POST
// /missions/import): everything the database holds about it, as one JSON document.
//
// Format (version 3; versions 1 and 2 are read too: see below):
//   {"format": "unisat-mission-bundle", "version": 3,
//    "mission": {"name", "state", "source", "planner", "seed", "scenario" (a string or null),
//                "speed", "created_ms", "updated_ms", "error" (a string, "" when none)},
//    "definition": <the stored definition: what mission_request_to_json produces>,
//    "scans": [<scan message: api/wire/mission_json.h scan_to_json>, ...],
//    "ticks": [{"t", "at_ms", "clouds": [the labels with a particle cloud at this tick],
//               "particles": [{"label", "count", "data": base64 of the cloud as the database
//               stores it (db/cloud_blob.h: a 20-byte box header, then 6 bytes a point)}],
//               "tick": <tick message: api/wire/tick_json.h>}, ...],
//    "events": [{"t" (-1 when none), "at_ms", "kind", "event": {...}}, ...]}
// Scans and ticks are in increasing t, one scan per tick and one tick per scan, all before
// the definition's duration; an event belongs to a stored tick or to none. A tick's
// "particles" are the clouds stored with it (those that moved: db/cloud_blob.h); each label of
// its "clouds" is drawn from the last cloud of that label at or before it, so one must exist.
//
// Version 2 (before issue 33) had no "clouds", and every tick's "particles" held every cloud as
// count float32 x, y, w triples (12 bytes a point); an import stores them as version 3 does.
// Version 1 is from before "unisat" named the goal-directed planner: its planner "unisat" is
// read as "unisat-paper" (as the database's migration 2 renames it), and its clouds as version 2's.
//
// The structs mirror the database's rows without depending on db/ (api/ sits below it).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "api/wire/mission_request.h"
#include "engine/core/param_error.h"

namespace unisat::api {

inline constexpr const char* kBundleFormat = "unisat-mission-bundle";
inline constexpr int kBundleVersion = 3;
/// Most particles one label of one tick may have in a bundle.
inline constexpr int kMaxBundleParticles = 1000000;

/// One label's cloud: `count` points in `blob`, as the database stores them (version 3) or as
/// float32 x, y, w triples (MissionBundle::float_clouds: versions 1 and 2).
struct BundleParticles {
  std::string label;
  int count = 0;
  std::string blob;
};
/// A stored tick: the columns the database indexes, taken from the tick message `json`.
struct BundleTick {
  int t = 0;
  std::int64_t at_ms = 0;
  double agent_x = 0, agent_y = 0;
  int action = 0;
  double entropy = 0;
  std::optional<double> ospa2;
  int estimates = 0;  ///< number of estimates in the message
  std::string json;   ///< the tick message as JSON text
  std::vector<BundleParticles> particles;
  std::vector<std::string> clouds;  ///< the labels with a cloud (version 3; empty before)
};
struct BundleScan {
  int t = 0;
  std::string json;  ///< {"t", "agent", "detections"}
};
struct BundleEvent {
  int t = -1;  ///< the tick it belongs to, -1 when none
  std::int64_t at_ms = 0;
  std::string kind;
  std::string json;  ///< a JSON object as text
};
struct BundleMission {
  std::string name, state, source, planner, scenario, error;  ///< scenario: built-in name or ""
  std::uint64_t seed = 0;
  double speed = 0;
  std::int64_t created_ms = 0, updated_ms = 0;
};
struct MissionBundle {
  BundleMission mission;
  std::string definition_json;  ///< mission_request_to_json(request), dumped
  MissionRequest request;       ///< the definition, parsed
  std::vector<BundleScan> scans;
  std::vector<BundleTick> ticks;
  std::vector<BundleEvent> events;
  /// A bundle of version 1 or 2: every tick's every cloud, as float32 triples.
  bool float_clouds = false;
};

/// Writes a bundle by appending text: an export can be tens of MB and its ticks, scans and
/// events are stored as JSON text already, so they are embedded as they are instead of being
/// parsed into one large tree. Add all scans, then all ticks, then all events (the sections
/// are written in that order; adding to a section already closed throws std::logic_error),
/// then finish(). The text rows must be JSON (they are the database's own); the result is a
/// bundle parse_bundle accepts when the rows are consistent (see the format above).
class BundleWriter {
 public:
  /// `definition_json`: the stored definition as JSON text.
  explicit BundleWriter(const BundleMission& mission, const std::string& definition_json);

  void add_scan(const BundleScan& scan);
  /// Embeds tick.json as it is, with its clouds and the particle blobs (the stored ones) in
  /// base64; the other fields of `tick` are not written (parse_bundle takes them from the
  /// message again).
  void add_tick(const BundleTick& tick);
  void add_event(const BundleEvent& event);
  /// The bundle's JSON text; the writer is used up.
  std::string finish() &&;

 private:
  enum class Section { Scans, Ticks, Events };
  void enter(Section s);

  std::string out_;
  Section section_ = Section::Scans;
  bool first_ = true;  ///< nothing written in the current section yet
};

/// A bundle checked as a whole: its format and version, the mission's fields, the definition
/// (mission_request_from_json) and its agreement with the mission, every scan, tick and event
/// and their consistency with one another. An error names the offending field with a JSON
/// pointer into the bundle ("/ticks/3/t") and says what is wrong.
std::variant<MissionBundle, ParamError> parse_bundle(const nlohmann::json& j);

}  // namespace unisat::api
