// The mission store: one SQLite file in WAL mode with versioned migrations. It holds every
// mission's inputs (definition, seed, scans) and outputs (ticks, particle snapshots,
// events) as rows; JSON documents are stored as text and never parsed here. db/ depends
// on SQLite only (not on the engine or the api).
//
// Durability: every write is one transaction; write_tick() writes a tick with its scan,
// particles, events and the mission's tick count together, so a crash loses at most the
// tick being written. Opening a file that is not a SQLite database, another application's, one
// whose header or schema is corrupt, or one migrated by a newer binary fails with a clear
// message and changes nothing. Opening reads the header and the schema only, so it takes the
// same time on a file of 1 MB or 10 GB; corruption further in is found by db/integrity.h.
// Thread-safety: every method may be called from any thread (one connection behind a
// mutex; WAL lets other processes read meanwhile).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace unisat::db {

/// The error text of a write or read that names a mission the file does not have.
inline constexpr const char* kNoSuchMission = "no such mission";

/// Schema version this binary migrates to.
int current_schema_version();

struct MissionRow {
  std::string id;               ///< "m-..." (chosen by the caller)
  std::string name;
  std::string state;            ///< draft, running, paused, finished, stopped, failed, interrupted
  std::string source;           ///< simulated | live
  std::string planner;
  std::uint64_t seed = 0;
  std::string scenario;         ///< built-in scenario name, or ""
  std::string definition_json;  ///< the full create request (with defaults filled in)
  double speed = 0.0;           ///< ticks per second, 0 = as fast as possible
  std::int64_t created_ms = 0;  ///< Unix milliseconds
  std::int64_t updated_ms = 0;
  int ticks = 0;                ///< ticks stored
  std::string error;            ///< why it failed, or ""
};

struct ScanRow {
  int t = 0;
  std::string json;  ///< {"t", "agent", "detections"}
};

struct ParticleRow {
  std::string label;  ///< "c0:1"
  int count = 0;      ///< points in `blob`
  /// The cloud quantised to its box (db/cloud_blob.h: stored_cloud_bytes(count) bytes).
  std::string blob;
  int t = -1;         ///< the tick it was stored with (as read back; ignored on a write)
};

struct EventRow {
  std::int64_t id = 0;   ///< assigned by the store
  int t = -1;            ///< tick it belongs to, -1 when none
  std::int64_t at_ms = 0;
  std::string kind;      ///< "state", "error", ...
  std::string json;
};

struct TickRow {
  int t = 0;
  std::int64_t at_ms = 0;
  double agent_x = 0.0, agent_y = 0.0;
  int action = 0;
  double entropy = 0.0;
  std::optional<double> ospa2;  ///< when truth is known
  int estimates = 0;            ///< number of estimated tracks
  std::string json;             ///< the tick message as the stream sent it
};

/// What one tick writes, in one transaction.
struct TickWrite {
  std::string mission_id;
  TickRow tick;
  std::optional<ScanRow> scan;          ///< the scan the tick consumed
  /// The clouds stored with this tick (db/cloud_blob.h: CloudThinner picks them), one row per
  /// label; a label of `clouds` without one here is drawn from its last stored cloud.
  std::vector<ParticleRow> particles;
  /// Every label that has a cloud at this tick (the labels of `particles` are added).
  std::vector<std::string> clouds;
  std::vector<EventRow> events;
};

/// One tick of an import, with its particle rows.
struct ImportTick {
  TickRow tick;
  std::vector<ParticleRow> particles;
  std::vector<std::string> clouds;  ///< as TickWrite::clouds
};

/// A whole mission to write at once (import_mission).
struct MissionImport {
  MissionRow row;                 ///< row.id chosen by the caller; row.ticks is written as given
  std::vector<ScanRow> scans;
  std::vector<ImportTick> ticks;
  std::vector<EventRow> events;   ///< EventRow::id ignored (new ids assigned), order kept
};

/// Which missions prune() deletes: those in one of `states` that are older than
/// `older_than_ms` or beyond the newest `keep` of them. With neither limit set nothing goes.
struct RetentionPolicy {
  /// Delete missions whose updated_ms < this (absolute Unix ms).
  std::optional<std::int64_t> older_than_ms;
  /// Keep only the `keep` most recently updated of the eligible ones.
  std::optional<int> keep;
  /// Only missions in these states are eligible (e.g. finished, stopped, failed).
  std::vector<std::string> states;
};

/// One small transaction of a retention that removes a mission's rows a few ticks at a time
/// (Store::remove_particles_step, Store::delete_mission_step), so that the writes of running
/// missions wait for one step at most, never for a whole mission.
struct RetentionStep {
  std::string error;      ///< "" or the SQLite error (nothing changed)
  std::int64_t rows = 0;  ///< rows deleted by this step
  bool done = false;      ///< nothing of that kind is left (the mission is gone, or has no particles)
  bool refused = false;   ///< the mission is absent or not in one of the states allowed: nothing done
};

struct MissionFilter {
  std::optional<std::string> state;
  /// Pagination: rows strictly after this (created_ms, id) in (created_ms, id) order.
  std::optional<std::pair<std::int64_t, std::string>> after;
  int limit = 50;
};

class Store {
 public:
  /// Opens (creating and migrating when needed) the database at `path`, or ":memory:".
  /// Error text names the file and the reason ("not a SQLite database", "schema version 7
  /// is newer than this binary's 1", "database disk image is malformed" when the schema
  /// cannot be read). No integrity check runs here (db/integrity.h).
  static std::variant<std::unique_ptr<Store>, std::string> open(const std::string& path);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version() const;
  const std::string& path() const;
  /// True when the file could only be opened for reading (e.g. mode 0444): every write then
  /// returns an error ("attempt to write a readonly database").
  bool read_only() const;
  /// True when the file was renamed or deleted since it was opened (and is not back at its
  /// path): every write then returns an error naming that, and nothing is written.
  bool moved() const;

  // Every write returns "" or the SQLite error text (disk full, read-only, ...); a failed
  // write changes nothing.
  std::string insert_mission(const MissionRow& m);
  /// Sets state, updated_ms and error. "" when done; "no such mission" when absent.
  std::string update_mission_state(const std::string& id, const std::string& state, std::int64_t updated_ms,
                                   const std::string& error = "");
  std::string update_mission_speed(const std::string& id, double speed, std::int64_t updated_ms);
  /// Deletes the mission and all its rows in one transaction. "" when done; "no such
  /// mission" when absent (kNoSuchMission); otherwise the SQLite error and nothing was deleted.
  std::string delete_mission(const std::string& id);
  /// Writes the mission and all its rows in one transaction: "" when done, else the SQLite
  /// error text and nothing was written (a duplicate id is an error). Particle blobs are
  /// checked as write_tick() checks them; the rows are not checked against each other.
  std::string import_mission(const MissionImport& m);
  /// Deletes the eligible missions (each with all its rows) in one transaction; returns their
  /// ids (empty on error, with `error` set).
  /// Eligible: state in p.states. Deleted: eligible AND (updated_ms < p.older_than_ms OR not
  /// among the newest p.keep eligible by (updated_ms, id) descending). The ids are in
  /// (updated_ms, id) order; `error` is "" on success. A negative keep is an error.
  std::vector<std::string> prune(const RetentionPolicy& p, std::string& error);
  /// The ids prune(p) would delete, in the same order, deleting nothing (empty with `error`
  /// set on failure).
  std::vector<std::string> prune_candidates(const RetentionPolicy& p, std::string& error) const;
  /// The missions in one of `states`, oldest first by (updated_ms, id), each with whether it
  /// still holds particle rows (one index seek each).
  std::vector<std::pair<std::string, bool>> missions_oldest_first(const std::vector<std::string>& states) const;
  /// In one transaction, when mission `id` is in one of `states`: deletes the particle rows of
  /// its latest `max_ticks` ticks that have any, and empties the cloud lists of the ticks from
  /// the first of those on (a tick draws the last cloud stored at or before it, so the ticks
  /// before keep theirs: consistent after every step). Its ticks, scans and events stay (a
  /// replay then draws no clouds for them). done when it has no particle row left.
  RetentionStep remove_particles_step(const std::string& id, int max_ticks, const std::vector<std::string>& states);
  /// In one transaction, when mission `id` is in one of `states`: deletes its last `max_ticks`
  /// ticks with their scans, particle rows and events and sets missions.ticks to the last
  /// tick left + 1, so that after every step the mission is consistent (check_mission finds
  /// nothing; a crash between steps leaves a shorter mission, not a broken one); with no tick
  /// left it deletes the mission row and its remaining events (done).
  RetentionStep delete_mission_step(const std::string& id, int max_ticks, const std::vector<std::string>& states);
  std::optional<MissionRow> mission(const std::string& id) const;
  /// Missions in (created_ms, id) order, filtered; at most filter.limit rows.
  std::vector<MissionRow> missions(const MissionFilter& filter) const;
  /// Marks every mission in `from_state` as `to_state` (start-up: running -> interrupted);
  /// returns the ids changed.
  std::vector<std::string> transition_all(const std::string& from_state, const std::string& to_state,
                                          std::int64_t at_ms);

  /// Writes one tick: tick row, scan, particle rows, events, and missions.ticks = t + 1,
  /// updated_ms = tick.at_ms. A tick t that already exists for the mission is an error.
  std::string write_tick(const TickWrite& w);
  std::string add_event(const std::string& mission_id, const EventRow& e);

  /// Ticks with from <= t <= to in t order, at most `limit`.
  std::vector<TickRow> ticks(const std::string& mission_id, int from, int to, int limit) const;
  /// Calls `fn` with every stored tick with from <= t <= to, in t order, until it returns
  /// false; reads them a page at a time (the store is not locked while `fn` runs).
  void for_each_tick(const std::string& mission_id, int from, int to,
                     const std::function<bool(const TickRow&)>& fn) const;
  std::optional<TickRow> tick(const std::string& mission_id, int t) const;
  /// The stored tick nearest to t in one direction, for a replay that seeks by time (a live
  /// mission may skip t values): forward, the smallest t' >= t; reverse (forward = false), the
  /// largest t' <= t. nullopt when there is none.
  std::optional<TickRow> next_tick(const std::string& mission_id, int t, bool forward) const;
  /// The smallest and largest stored t, nullopt when the mission has no ticks.
  std::optional<std::pair<int, int>> tick_range(const std::string& mission_id) const;
  std::vector<ScanRow> scans(const std::string& mission_id) const;
  /// The clouds a replay draws at tick t: for each label that has a cloud at t, the last one
  /// stored at or before t (its ParticleRow::t), in label order. Empty for a tick not stored.
  std::vector<ParticleRow> particles(const std::string& mission_id, int t) const;
  /// The clouds stored with tick t itself, in label order (an export writes these).
  std::vector<ParticleRow> stored_particles(const std::string& mission_id, int t) const;
  /// The labels that have a cloud at tick t (TickWrite::clouds), in label order.
  std::vector<std::string> cloud_labels(const std::string& mission_id, int t) const;
  std::vector<EventRow> events(const std::string& mission_id) const;

  /// Every stored mission's id and state (for the metrics' count of missions by state).
  std::vector<std::pair<std::string, std::string>> mission_states() const;
  /// Rows per table (missions, ticks, scans, particles, events), for tests and metrics.
  std::vector<std::pair<std::string, std::int64_t>> row_counts() const;
  /// page_count * page_size of the main database, for a size check (0 on error). That is the
  /// database as of the last commit, including pages not yet checkpointed from the WAL; the
  /// -wal and -shm files' own sizes are excluded (the -wal file keeps old page versions and
  /// only shrinks at a truncating checkpoint).
  std::int64_t size_bytes() const;
  /// The bytes of the pages that hold rows: size_bytes() less the free pages that deleted rows
  /// left (SQLite reuses them before it grows the file; 0 on error). What --retain-bytes bounds.
  std::int64_t bytes_in_use() const;
  /// Pages this connection has read from the file (and its WAL) since it was opened
  /// (SQLITE_DBSTATUS_CACHE_MISS; -1 when unknown): the evidence that opening reads the
  /// header and the schema, not the history.
  std::int64_t pages_read() const;
  /// What is wrong with one mission's stored rows, empty when consistent: missions.ticks
  /// equals the largest stored t + 1 (0 without ticks); every tick has a scan with the same t
  /// and every scan a tick; particle rows only belong to stored ticks; events refer to no t
  /// beyond the last tick; tick JSON texts are non-empty. Each problem is one sentence naming
  /// the t, in that order of checks, then by t (events by id). A mission that is not stored
  /// gives "no such mission"; a failed read gives its error text.
  std::vector<std::string> check_mission(const std::string& mission_id) const;

 private:
  Store();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace unisat::db
